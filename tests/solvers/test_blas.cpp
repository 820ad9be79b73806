// The BLAS/LAPACK kernels under the dense methods, against Eigen's own arithmetic: blocks with
// an outer stride, the triangle each routine reads and writes, LAPACK's info codes, misuse as an
// exception, and the thread count (one unless set).
#include "fisherkit/solvers/blas.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cstdlib>
#include <stdexcept>
#include <vector>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

TEST(BlasThreads, OneThreadUnlessTheEnvironmentOrTheProgramSaysOtherwise) {
  // The default applies only when the user set no OPENBLAS_NUM_THREADS (theirs is kept); what the
  // program sets applies either way.
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
    EXPECT_EQ(blas_threads(), 1);
  }
  set_blas_threads(2);
  EXPECT_EQ(blas_threads(), 2);
  set_blas_threads(1);
  EXPECT_EQ(blas_threads(), 1);
  EXPECT_THROW(set_blas_threads(0), std::invalid_argument);
  EXPECT_THROW(set_blas_threads(-3), std::invalid_argument);
  EXPECT_EQ(blas_threads(), 1);
}

TEST(BlasVersion, NamesOpenBlas) {
  EXPECT_NE(blas_version().find("OpenBLAS"), std::string::npos) << blas_version();
}

TEST(Gemm, MatchesEigenForEveryTransposeOnBlocks) {
  const Matrix a = random_matrix(9, 7, 1), b = random_matrix(7, 9, 2);
  Matrix big = random_matrix(12, 12, 3);
  const Matrix before = big;
  auto c = big.block(2, 1, 9, 9);  // outer stride 12
  blas::gemm(blas::Op::none, blas::Op::none, 2.0, a, b, 0.5, c);
  Matrix expected = before;
  expected.block(2, 1, 9, 9) = 2.0 * a * b + 0.5 * before.block(2, 1, 9, 9);
  EXPECT_LE((big - expected).norm(), 1e-13 * expected.norm());

  Matrix u(9, 9);
  blas::gemm(blas::Op::transpose, blas::Op::transpose, 1.0, b, a, 0.0, u);
  EXPECT_LE((u - b.transpose() * a.transpose()).norm(), 1e-13 * u.norm());
  Matrix t(7, 7);
  blas::gemm(blas::Op::transpose, blas::Op::none, 1.0, a, a, 0.0, t);
  EXPECT_LE((t - a.transpose() * a).norm(), 1e-13 * t.norm());
  Matrix wrong(3, 3);
  EXPECT_THROW(blas::gemm(blas::Op::none, blas::Op::none, 1.0, a, b, 0.0, wrong),
               std::invalid_argument);
  EXPECT_THROW(blas::gemm(blas::Op::none, blas::Op::none, 1.0, a, a, 0.0, t),
               std::invalid_argument);
}

TEST(Syrk, FillsTheLowerTriangleAndLeavesTheUpperAlone) {
  const Matrix j = random_matrix(5, 8, 4);
  Matrix c = Matrix::Constant(8, 8, 7.0);
  blas::syrk_lower(blas::Op::transpose, 0.5, j, 0.0, c);
  const Matrix expected = 0.5 * j.transpose() * j;
  for (Eigen::Index col = 0; col < 8; ++col)
    for (Eigen::Index row = 0; row < 8; ++row) {
      if (row >= col)
        EXPECT_NEAR(c(row, col), expected(row, col), 1e-13) << row << ", " << col;
      else
        EXPECT_EQ(c(row, col), 7.0) << row << ", " << col;
    }
  Matrix g;
  scaled_jjt(j, 2.0, g);
  EXPECT_LE((g - 2.0 * j * j.transpose()).norm(), 1e-13 * g.norm());
  scaled_jtj(j, 0.25, g);
  EXPECT_LE((g - 0.25 * j.transpose() * j).norm(), 1e-13 * g.norm());
  EXPECT_TRUE(g == g.transpose());  // mirrored, not recomputed
  Matrix wrong(5, 5);
  EXPECT_THROW(blas::syrk_lower(blas::Op::transpose, 1.0, j, 0.0, wrong), std::invalid_argument);
}

TEST(Symv, ReadsOnlyTheLowerTriangle) {
  Matrix a = spd_with_condition(6, 10, 5);
  const Vector x = random_vector(6, 6);
  const Vector expected = a * x;
  a.triangularView<Eigen::StrictlyUpper>().setConstant(1e6);
  Vector y = Vector::Ones(6);
  blas::symv_lower(1.0, a, x, 0.0, y);
  EXPECT_LE((y - expected).norm(), 1e-13 * expected.norm());
  Vector short_y(5);
  EXPECT_THROW(blas::symv_lower(1.0, a, x, 0.0, short_y), std::invalid_argument);
}

TEST(Potrf, FactorsAnSpdMatrixAndReportsTheFailingMinor) {
  const Matrix a = spd_with_condition(10, 100, 7);
  Matrix l = a;
  ASSERT_EQ(lapack::potrf_lower(l), 0);
  const Matrix lower = l.triangularView<Eigen::Lower>();
  EXPECT_LE((lower * lower.transpose() - a).norm(), 1e-13 * a.norm());
  Vector b = random_vector(10, 8);
  const Vector rhs = b;
  lapack::potrs_lower(l, b);
  EXPECT_LE((a * b - rhs).norm(), 1e-12 * rhs.norm());

  Vector eigenvalues(4);
  eigenvalues << 1, 2, -3, 4;
  Matrix indefinite = with_eigenvalues(eigenvalues, 9);
  EXPECT_GT(lapack::potrf_lower(indefinite), 0);
  Matrix minor3 = Matrix::Identity(4, 4);
  minor3(2, 2) = -1;
  EXPECT_EQ(lapack::potrf_lower(minor3), 3);
  Matrix rectangular(3, 4);
  EXPECT_THROW(lapack::potrf_lower(rectangular), std::invalid_argument);
}

TEST(GetrfGetri, InvertAGeneralMatrixAndReportAnExactZeroPivot) {
  const Matrix a = random_matrix(30, 30, 10) + 3 * Matrix::Identity(30, 30);
  Matrix lu = a;
  std::vector<int> pivots;
  ASSERT_EQ(lapack::getrf(lu, pivots), 0);
  EXPECT_EQ(pivots.size(), 30u);
  ASSERT_EQ(lapack::getri(lu, pivots), 0);
  EXPECT_LE((lu * a - Matrix::Identity(30, 30)).norm(), 1e-11);

  Matrix zero_column = Matrix::Identity(3, 3);
  zero_column(1, 1) = 0;
  EXPECT_EQ(lapack::getrf(zero_column, pivots), 2);
  EXPECT_THROW(lapack::getri(zero_column, std::vector<int>(2)), std::invalid_argument);
}

TEST(Syevd, MatchesEigensSolver) {
  const Matrix a = with_eigenvalues(Vector::LinSpaced(20, -2, 5), 11);
  Matrix v = a;
  v.triangularView<Eigen::StrictlyUpper>().setZero();  // only the lower triangle is read
  Vector w;
  ASSERT_EQ(lapack::syevd_lower(v, w), 0);
  EXPECT_LE((w - Vector::LinSpaced(20, -2, 5)).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LE((a * v - v * w.asDiagonal()).norm(), 1e-12);
  EXPECT_LE((v.transpose() * v - Matrix::Identity(20, 20)).norm(), 1e-13);
}

TEST(Kernels, EmptyMatricesAreNoOps) {
  Matrix empty(0, 0);
  Vector w;
  std::vector<int> pivots;
  EXPECT_EQ(lapack::potrf_lower(empty), 0);
  EXPECT_EQ(lapack::getrf(empty, pivots), 0);
  EXPECT_EQ(lapack::getri(empty, pivots), 0);
  EXPECT_EQ(lapack::syevd_lower(empty, w), 0);
  EXPECT_EQ(w.size(), 0);
  Matrix g;
  scaled_jtj(Matrix(3, 0), 1.0, g);
  EXPECT_EQ(g.rows(), 0);
}

}  // namespace
