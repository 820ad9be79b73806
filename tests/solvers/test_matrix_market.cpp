// Matrix Market reading and writing: the formats of ../shared/golden/solvers, round trips, and a
// clear error (file and line) for every kind of corrupt file.
#include "fisherkit/solvers/matrix_market.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using namespace fisherkit::solvers;
using ::testing::HasSubstr;

namespace {

const std::string kGolden = std::string(FISHERKIT_SHARED_DIR) + "/golden/solvers/";

class MatrixMarketTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // The message of the runtime_error thrown by reading `text`.
  std::string error_of(const std::string& text) {
    const std::string p = file("bad.mtx", text);
    try {
      read_matrix_market(p);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return "";
  }

  fisherkit::test_support::ScratchFolder dir_{"matrix_market"};
};

TEST_F(MatrixMarketTest, ReadsASymmetricArrayStoringTheLowerTriangle) {
  const auto a = read_matrix_market(file("a.mtx",
                                         "%%MatrixMarket matrix array real symmetric\n"
                                         "% a comment\n"
                                         "3 3\n1\n2\n3\n4\n5\n6\n"));
  Eigen::Matrix3d expected;
  expected << 1, 2, 3, 2, 4, 5, 3, 5, 6;
  EXPECT_EQ(a, expected);
}

TEST_F(MatrixMarketTest, ReadsAGeneralArrayColumnByColumn) {
  const auto a = read_matrix_market(
      file("a.mtx", "%%MatrixMarket matrix array real general\n2 3\n1\n2\n3\n4\n5\n6\n"));
  Eigen::Matrix<double, 2, 3> expected;
  expected << 1, 3, 5, 2, 4, 6;
  EXPECT_EQ(a, expected);
}

TEST_F(MatrixMarketTest, ReadsASymmetricCoordinateFileAndMirrorsIt) {
  const auto a = read_matrix_market(file("a.mtx",
                                         "%%MatrixMarket matrix coordinate real symmetric\n"
                                         "3 3 4\n1 1 2.5\n2 1 -1\n3 3 4\n3 2 7e-1\n"));
  Eigen::Matrix3d expected;
  expected << 2.5, -1, 0, -1, 0, 0.7, 0, 0.7, 4;
  EXPECT_EQ(a, expected);
}

TEST_F(MatrixMarketTest, ReadsIntegerFieldsAndMixedCaseHeaders) {
  const auto a = read_matrix_market(
      file("a.mtx", "%%MatrixMarket MATRIX Coordinate Integer General\n2 2 1\n2 1 3\n"));
  EXPECT_EQ(a(1, 0), 3.0);
  EXPECT_EQ(a(0, 0), 0.0);
}

TEST_F(MatrixMarketTest, KeepsNonFiniteEntriesForTheSolversToReport) {
  const auto a = read_matrix_market(
      file("a.mtx", "%%MatrixMarket matrix array real symmetric\n2 2\n1\nnan\ninf\n"));
  EXPECT_TRUE(std::isnan(a(1, 0)));
  EXPECT_TRUE(std::isnan(a(0, 1)));
  EXPECT_TRUE(std::isinf(a(1, 1)));
}

TEST_F(MatrixMarketTest, ReadsEveryGoldenMatrixAsASymmetricMatrix) {
  for (const char* name : {"c01_spd_well_n50", "c02_fisher_damped", "c06_neumann_laplacian_n500",
                           "c09d_zero_rhs_n20"}) {
    SCOPED_TRACE(name);
    const auto a = read_matrix_market(kGolden + name + "/A.mtx");
    const auto b = read_matrix_market_vector(kGolden + name + "/b.mtx");
    ASSERT_EQ(a.rows(), a.cols());
    EXPECT_EQ(b.size(), a.rows());
    EXPECT_EQ(a, a.transpose());
  }
  // The Neumann Laplacian is a coordinate file: diagonal 2 except the corners, off-diagonals -1.
  const auto l = read_matrix_market(kGolden + "c06_neumann_laplacian_n500/A.mtx");
  EXPECT_EQ(l(0, 0), 1.0);
  EXPECT_EQ(l(1, 1), 2.0);
  EXPECT_EQ(l(1, 0), -1.0);
  EXPECT_EQ(l(2, 0), 0.0);
  EXPECT_NEAR(l.rowwise().sum().cwiseAbs().maxCoeff(), 0.0, 0.0);
}

TEST_F(MatrixMarketTest, ReadsTheGoldenJacobianAsAGeneralMatrix) {
  const auto j = read_matrix_market(kGolden + "c02_fisher_damped/J.mtx");
  EXPECT_EQ(j.rows(), 64);
  EXPECT_EQ(j.cols(), 450);
}

TEST_F(MatrixMarketTest, VectorsRoundTripExactly) {
  std::mt19937_64 engine(7);
  std::normal_distribution<double> normal;
  Eigen::VectorXd x(257);
  for (auto& v : x) v = normal(engine) * std::pow(10.0, normal(engine) * 50);
  x[0] = 0.1;
  x[1] = -0.0;
  x[2] = 5e-324;
  x[3] = 1.7976931348623157e308;
  write_matrix_market_vector(path("x.mtx"), x, "round trip");
  const auto y = read_matrix_market_vector(path("x.mtx"));
  ASSERT_EQ(y.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) EXPECT_EQ(y[i], x[i]) << i;
}

TEST_F(MatrixMarketTest, SymmetricMatricesRoundTripExactly) {
  std::mt19937_64 engine(11);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(9, 9);
  for (auto& v : a.reshaped()) v = normal(engine);
  a = (a + a.transpose()).eval() / 3.0;
  write_matrix_market(path("a.mtx"), a, true);
  EXPECT_EQ(read_matrix_market(path("a.mtx")), a);
  Eigen::MatrixXd g = a.leftCols(4);
  write_matrix_market(path("g.mtx"), g, false);
  EXPECT_EQ(read_matrix_market(path("g.mtx")), g);
}

TEST_F(MatrixMarketTest, AVectorFileMustHoldOneColumn) {
  const std::string p = file("a.mtx", "%%MatrixMarket matrix array real general\n1 2\n1\n2\n");
  EXPECT_THAT([&] { read_matrix_market_vector(p); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("n x 1")));
}

TEST_F(MatrixMarketTest, AMissingFileIsAnErrorNamingIt) {
  const std::string p = path("does_not_exist.mtx");
  EXPECT_THAT([&] { read_matrix_market(p); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("does_not_exist.mtx")));
}

TEST_F(MatrixMarketTest, CorruptFilesAreErrorsNamingFileAndLine) {
  EXPECT_THAT(error_of(""), HasSubstr("empty file"));
  EXPECT_THAT(error_of("3 3\n1\n"), HasSubstr("bad.mtx:1: missing %%MatrixMarket header"));
  EXPECT_THAT(error_of("%%MatrixMarket vector array real general\n1 1\n1\n"),
              HasSubstr("unsupported object"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array complex general\n1 1\n1 0\n"),
              HasSubstr("unsupported field"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate pattern general\n1 1 1\n1 1\n"),
              HasSubstr("unsupported field"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real hermitian\n1 1\n1\n"),
              HasSubstr("unsupported symmetry"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real symmetric\n2 3\n1\n"),
              HasSubstr("must be square"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n%\n"),
              HasSubstr("missing size line"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n2 x\n"),
              HasSubstr("bad.mtx:2: bad column count"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n2 1\n1.5\n"),
              HasSubstr("file ends early"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n2 1\n1.5\n2.5x\n"),
              HasSubstr("bad.mtx:4: not a number: '2.5x'"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n2 1\n1.5\n2 3\n"),
              HasSubstr("bad.mtx:4: expected 1 value(s)"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n1 1\n1.5\n2.5\n"),
              HasSubstr("bad.mtx:4: unexpected data after the last entry"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1\n"),
              HasSubstr("bad.mtx:3: index (3, 1) out of range"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real general\n2 2 1\n0 1 1\n"),
              HasSubstr("out of range"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n2 1 1\n1 2 1\n"),
              HasSubstr("bad.mtx:4: duplicate entry (1, 2)"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 1\n"),
              HasSubstr("1 of 3 entries read"));
}

// A header is checked against what the file can hold before anything is allocated (issue 10:
// these headers made fisher_solve abort with std::bad_alloc).
TEST_F(MatrixMarketTest, AHeaderAnnouncingMoreThanTheFileHoldsIsRefusedBeforeAllocating) {
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n99999999999 1\n1\n"),
              HasSubstr("bad.mtx:2: the size line announces a 99999999999 x 1 array (99999999999 "
                        "entries), more than the file's"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real general\n4000000 4000000\n"),
              HasSubstr("bad.mtx:2: the size line announces a 4000000 x 4000000 array"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix array real symmetric\n"
                       "9223372036854775807 9223372036854775807\n"),
              HasSubstr("more than 2^64"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real general\n10 10 50\n1 1 1\n"),
              HasSubstr("bad.mtx:2: the size line announces 50 entries, more than the file's"));
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real symmetric\n2 2 4\n"
                       "1 1 1\n2 1 1\n2 2 1\n1 2 1\n"),
              HasSubstr("announces 4 entries, more than a 2 x 2 symmetric matrix has"));
  // A few bytes can announce a coordinate matrix of any size: the dense result has a cap.
  EXPECT_THAT(error_of("%%MatrixMarket matrix coordinate real general\n"
                       "9223372036854775807 9223372036854775807 1\n1 1 1\n"),
              HasSubstr("bad.mtx:2: a 9223372036854775807 x 9223372036854775807 matrix needs"));
  const std::string small = file("a.mtx",
                                 "%%MatrixMarket matrix coordinate real general\n"
                                 "1000 1000 1\n1 1 1\n");
  EXPECT_EQ(read_matrix_market(small).rows(), 1000);
  EXPECT_THAT([&] { read_matrix_market(small, MatrixMarketLimits{1 << 20}); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("more than the 0.000977 GiB this reader may use")));
  // Exactly as many bytes as the entries need is enough.
  EXPECT_EQ(
      read_matrix_market(file("b.mtx", "%%MatrixMarket matrix array real general\n3 1\n0\n0\n0"))
          .rows(),
      3);
}

TEST_F(MatrixMarketTest, AVectorFileAnnouncingSeveralColumnsIsRefusedAtItsSizeLine) {
  const std::string p =
      file("b.mtx", "%%MatrixMarket matrix array real general\n4000000 4000000\n");
  EXPECT_THAT([&] { read_matrix_market_vector(p); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("b.mtx:2: expected an n x 1 matrix, the size line announces 4000000 x "
                            "4000000")));
}

TEST_F(MatrixMarketTest, WritingToAnUnwritablePathIsAnError) {
  const std::string p = path("no_such_dir/x.mtx");
  EXPECT_THROW(write_matrix_market_vector(p, Eigen::VectorXd::Ones(2)), std::runtime_error);
}

}  // namespace
