// Gauss-Jordan inversion with partial pivoting: the paper's "true inverse".
#include "fisherkit/solvers/gauss_jordan.hpp"

#include "fisherkit/solvers/matrix_market.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

class GaussJordanInverse : public ::testing::TestWithParam<int> {};

TEST_P(GaussJordanInverse, MatchesTheLuInverseOfAGeneralMatrix) {
  const int n = GetParam();
  const Matrix a = random_matrix(n, n, 10 + n) + n * Matrix::Identity(n, n) * 0.1;
  const auto r = gauss_jordan_inverse(a);
  ASSERT_TRUE(r.ok()) << r.message;
  const Matrix reference = a.partialPivLu().inverse();
  EXPECT_LE((r.inverse - reference).norm(), 1e-10 * reference.norm());
  EXPECT_LE((r.inverse * a - Matrix::Identity(n, n)).norm(), 1e-10 * n);
}

// Sizes around the leaf and panel widths (8 and 16, and the former 128) exercise partial leaves,
// partial panels and several panels.
INSTANTIATE_TEST_SUITE_P(Sizes, GaussJordanInverse,
                         ::testing::Values(1, 2, 7, 8, 9, 63, 64, 65, 127, 128, 129, 200, 257));

// The blocking reorders the arithmetic, never the result: every panel and leaf width, down to
// one column (a dgemm per step), gives the same inverse to rounding, row interchanges included.
TEST(GaussJordan, EveryBlockingGivesTheSameInverse) {
  const Eigen::Index n = 75;
  Matrix a = random_matrix(n, n, 21);  // a general matrix: partial pivoting swaps rows throughout
  const Matrix reference = a.partialPivLu().inverse();
  struct Blocking {
    Eigen::Index panel, leaf;
  };
  for (const Blocking b : {Blocking{1, 1}, Blocking{5, 2}, Blocking{16, 16}, Blocking{32, 3},
                           Blocking{75, 8}, Blocking{200, 8}}) {
    SCOPED_TRACE(std::to_string(b.panel) + " / " + std::to_string(b.leaf));
    Matrix m = a;
    detail::GaussJordanElimination e(m, 1e-300, b.panel, b.leaf);
    ASSERT_TRUE(e.run());
    EXPECT_LE((m - reference).norm(), 1e-11 * reference.norm());
  }
}

// On a Fisher system — low rank plus a small damping, where blocked Gauss-Jordan's explicit block
// elimination matrices grow — the default blocking solves as accurately as the unblocked
// elimination (within a small factor; 128-column panels were 1,900 times worse on this system).
TEST(GaussJordan, TheBlockingKeepsTheUnblockedResidualOnAFisherSystem) {
  const std::string dir = std::string(FISHERKIT_SHARED_DIR) + "/golden/solvers/c02_fisher_damped/";
  const Matrix a = read_matrix_market(dir + "A.mtx");
  const Vector b = read_matrix_market_vector(dir + "b.mtx");
  const auto residual = [&](Eigen::Index panel, Eigen::Index leaf) {
    Matrix m = a;
    detail::GaussJordanElimination e(m, 1e-300, panel, leaf);
    EXPECT_TRUE(e.run());
    return (a * (m * b) - b).norm() / b.norm();
  };
  const double unblocked = residual(1, 1);
  EXPECT_LT(unblocked, 1e-9);
  EXPECT_LE(residual(kGaussJordanPanel, kGaussJordanLeaf), 4 * unblocked);
  const SolveResult r = gauss_jordan_solve(a, b);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE((a * r.x - b).norm() / b.norm(), 4 * unblocked);
}

TEST(GaussJordan, PivotsWhereAZeroDiagonalWouldStopNaiveElimination) {
  Matrix a(3, 3);
  a << 0, 1, 2, 1, 0, 3, 4, -3, 8;
  const auto r = gauss_jordan_inverse(a);
  ASSERT_TRUE(r.ok());
  EXPECT_LE((r.inverse * a - Matrix::Identity(3, 3)).norm(), 1e-14);
}

TEST(GaussJordan, SolvesTheDampedSystemAndReturnsItsInverse) {
  const Matrix j = random_matrix(20, 60, 3);
  const Matrix a = fisher_matrix(j, 1.0 / 20, 0.0);
  const Vector b = random_vector(60, 4);
  Matrix inverse;
  const auto r = gauss_jordan_solve(a, b, 1e-2, &inverse);
  ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
  Matrix damped = a;
  damped.diagonal().array() += 1e-2;
  EXPECT_LE((damped * r.x - b).norm(), 1e-10 * b.norm());
  EXPECT_LE((inverse * damped - Matrix::Identity(60, 60)).norm(), 1e-9);
  EXPECT_EQ(r.stats.iterations, 1);
  EXPECT_EQ(r.stats.operator_applications, 0);
}

TEST(GaussJordan, ReportsSingularForARankDeficientMatrix) {
  const Matrix j = random_matrix(10, 40, 5);
  const auto r = gauss_jordan_solve(j.transpose() * j, random_vector(40, 6));
  EXPECT_EQ(r.status, Status::singular);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("singular"), std::string::npos);
  EXPECT_FALSE(r.x.allFinite());  // never a plausible-looking garbage x
}

TEST(GaussJordan, ReportsSingularForTheZeroMatrixAndAnExactlyDependentRow) {
  EXPECT_EQ(gauss_jordan_inverse(Matrix::Zero(3, 3)).status, Status::singular);
  Matrix a(3, 3);
  a << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  EXPECT_EQ(gauss_jordan_inverse(a).status, Status::singular);
}

TEST(GaussJordan, DampingMakesASingularMatrixInvertible) {
  const Matrix j = random_matrix(10, 40, 5);
  const auto r = gauss_jordan_solve(j.transpose() * j / 10.0, random_vector(40, 6), 1e-3);
  EXPECT_EQ(r.status, Status::solved_rtol);
}

TEST(GaussJordan, HandlesOneByOneSystems) {
  EXPECT_DOUBLE_EQ(gauss_jordan_solve(Matrix::Constant(1, 1, 4.0), Vector::Constant(1, 2.0)).x[0],
                   0.5);
  EXPECT_DOUBLE_EQ(gauss_jordan_solve(Matrix::Constant(1, 1, -4.0), Vector::Constant(1, 2.0)).x[0],
                   -0.5);
  EXPECT_EQ(gauss_jordan_solve(Matrix::Zero(1, 1), Vector::Constant(1, 2.0)).status,
            Status::singular);
}

TEST(GaussJordan, ZeroRightHandSideGivesZero) {
  const auto r = gauss_jordan_solve(spd_with_condition(5, 10, 1), Vector::Zero(5));
  EXPECT_EQ(r.status, Status::zero_rhs);
  EXPECT_TRUE(r.x.isZero(0));
}

TEST(GaussJordan, NonFiniteInputIsAStatusNamingIt) {
  Matrix a = spd_with_condition(4, 10, 1);
  Vector b = Vector::Ones(4);
  b[2] = std::numeric_limits<double>::infinity();
  auto r = gauss_jordan_solve(a, b);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("right-hand side"), std::string::npos);
  a(1, 2) = std::numeric_limits<double>::quiet_NaN();
  r = gauss_jordan_solve(a, Vector::Ones(4));
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("matrix A"), std::string::npos);
}

TEST(GaussJordan, MisuseThrows) {
  EXPECT_THROW(gauss_jordan_inverse(Matrix::Ones(2, 3)), std::invalid_argument);
  EXPECT_THROW(gauss_jordan_solve(Matrix::Identity(2, 2), Vector::Ones(3)), std::invalid_argument);
  EXPECT_THROW(gauss_jordan_solve(Matrix::Identity(2, 2), Vector::Ones(2), -1.0),
               std::invalid_argument);
}

}  // namespace
