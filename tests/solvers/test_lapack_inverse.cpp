// The LAPACK inverse (dgetrf + dgetri): known inverses, agreement with Gauss-Jordan, singular
// matrices as a status, non-finite input as a status naming it, misuse as an exception.
#include "fisherkit/solvers/lapack_inverse.hpp"

#include "exact_problems.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

TEST(LapackInverse, GivesKnownInversesExactly) {
  // Integer matrices with unit determinant: every step of the LU is exact in binary.
  Matrix a(2, 2), expected(2, 2);
  a << 2, 1, 1, 1;
  expected << 1, -1, -1, 2;
  auto r = lapack_inverse(a);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.inverse, expected);
  Matrix b(3, 3), b_inverse(3, 3);
  b << 1, 2, 0, 0, 1, 0, 0, 0, 4;
  b_inverse << 1, -2, 0, 0, 1, 0, 0, 0, 0.25;
  r = lapack_inverse(b);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.inverse, b_inverse);
}

TEST(LapackInverse, PivotsWhereAZeroDiagonalWouldStopNaiveElimination) {
  Matrix a(3, 3);
  a << 0, 1, 2, 1, 0, 3, 4, -3, 8;
  const auto r = lapack_inverse(a);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE((r.inverse * a - Matrix::Identity(3, 3)).norm(), 1e-14);
}

class LapackInverseSizes : public ::testing::TestWithParam<int> {};

TEST_P(LapackInverseSizes, MatchesGaussJordanOnAGeneralMatrix) {
  const int n = GetParam();
  const Matrix a = random_matrix(n, n, 10 + n) + n * Matrix::Identity(n, n) * 0.1;
  const auto r = lapack_inverse(a, 0.25);
  const auto gj = gauss_jordan_inverse(a, 0.25);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(gj.ok()) << gj.message;
  EXPECT_LE((r.inverse - gj.inverse).norm(), 1e-10 * gj.inverse.norm());
  Matrix damped = a;
  damped.diagonal().array() += 0.25;
  EXPECT_LE((r.inverse * damped - Matrix::Identity(n, n)).norm(), 1e-10 * n);
}

// Around dgetrf's and dgetri's block sizes and OpenBLAS's recursive splits.
INSTANTIATE_TEST_SUITE_P(Sizes, LapackInverseSizes, ::testing::Values(1, 2, 7, 63, 64, 65, 200));

TEST(LapackInverse, SolvesTheDampedSystemAndReturnsItsInverse) {
  const Matrix j = random_matrix(20, 60, 3);
  const Matrix a = fisher_matrix(j, 1.0 / 20, 0.0);
  const Vector b = random_vector(60, 4);
  Matrix inverse;
  const auto r = lapack_inverse_solve(a, b, 1e-2, &inverse);
  ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
  Matrix damped = a;
  damped.diagonal().array() += 1e-2;
  EXPECT_LE((damped * r.x - b).norm(), 1e-10 * b.norm());
  EXPECT_LE((inverse * damped - Matrix::Identity(60, 60)).norm(), 1e-9);
  EXPECT_EQ(r.stats.iterations, 1);
  EXPECT_EQ(r.stats.operator_applications, 0);
}

TEST(LapackInverse, ASingularMatrixIsAStatusNeverAnExceptionOrGarbage) {
  // Rank 10 of 40: dgetrf finishes with rounding-level pivots, never an exact zero.
  const Matrix j = random_matrix(10, 40, 5);
  SolveResult r;
  ASSERT_NO_THROW(r = lapack_inverse_solve(j.transpose() * j, random_vector(40, 6)));
  EXPECT_EQ(r.status, Status::singular);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("singular"), std::string::npos);
  EXPECT_FALSE(r.x.allFinite());
  const auto inv = lapack_inverse(j.transpose() * j);
  EXPECT_EQ(inv.status, Status::singular);
  EXPECT_FALSE(inv.inverse.allFinite());
}

TEST(LapackInverse, AnExactlyZeroPivotIsSingular) {
  // dgetrf's info > 0 case, and a row that is an exact combination of the others.
  EXPECT_EQ(lapack_inverse(Matrix::Zero(3, 3)).status, Status::singular);
  Matrix a(3, 3);
  a << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  EXPECT_EQ(lapack_inverse(a).status, Status::singular);
  EXPECT_EQ(lapack_inverse_solve(Matrix::Zero(1, 1), Vector::Constant(1, 2.0)).status,
            Status::singular);
}

TEST(LapackInverse, DampingMakesASingularMatrixInvertible) {
  const Matrix j = random_matrix(10, 40, 5);
  const auto r = lapack_inverse_solve(j.transpose() * j / 10.0, random_vector(40, 6), 1e-3);
  EXPECT_EQ(r.status, Status::solved_rtol) << r.message;
}

TEST(LapackInverse, ZeroRightHandSideGivesZero) {
  const auto r = lapack_inverse_solve(spd_with_condition(5, 10, 1), Vector::Zero(5));
  EXPECT_EQ(r.status, Status::zero_rhs);
  EXPECT_TRUE(r.x.isZero(0));
}

TEST(LapackInverse, NonFiniteInputIsAStatusNamingIt) {
  Matrix a = spd_with_condition(4, 10, 1);
  Vector b = Vector::Ones(4);
  b[2] = std::numeric_limits<double>::infinity();
  auto r = lapack_inverse_solve(a, b);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("right-hand side"), std::string::npos);
  a(1, 2) = std::numeric_limits<double>::quiet_NaN();
  r = lapack_inverse_solve(a, Vector::Ones(4));
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("matrix A"), std::string::npos);
  EXPECT_EQ(lapack_inverse(a).status, Status::non_finite);
}

TEST(LapackInverse, AnInverseThatOverflowsIsNonFinite) {
  // A well-conditioned matrix of subnormal scale: its pivots pass the relative test (which
  // underflows to 0), and 1 / 4e-309 is beyond the largest double.
  const Matrix a = 4e-309 * Matrix::Identity(2, 2);
  const auto r = lapack_inverse(a);
  EXPECT_EQ(r.status, Status::non_finite) << r.message;
  EXPECT_NE(r.message.find("overflowed"), std::string::npos) << r.message;
}

TEST(LapackInverse, MisuseThrows) {
  EXPECT_THROW(lapack_inverse(Matrix::Ones(2, 3)), std::invalid_argument);
  EXPECT_THROW(lapack_inverse_solve(Matrix::Identity(2, 2), Vector::Ones(3)),
               std::invalid_argument);
  EXPECT_THROW(lapack_inverse_solve(Matrix::Identity(2, 2), Vector::Ones(2), -1.0),
               std::invalid_argument);
  EXPECT_THROW(lapack_inverse(Matrix::Identity(2, 2), std::nan("")), std::invalid_argument);
}

}  // namespace
