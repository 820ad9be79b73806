// Dense Cholesky of A + d I, with positive definiteness decided against the matrix scale.
#include "fisherkit/solvers/dense_cholesky.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

TEST(DenseCholesky, SolvesAnSpdSystemWithConditionNumberOneHundredMillion) {
  const Matrix a = spd_with_condition(60, 1e8, 1);
  const Vector x = random_vector(60, 2);
  const auto r = dense_cholesky(a, a * x);
  ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
  EXPECT_LE(relative_error(r.x, x), 1e-6);
  EXPECT_LE((a * r.x - a * x).norm(), 1e-12 * (a.norm() * x.norm()));
}

TEST(DenseCholesky, ReadsOnlyTheLowerTriangle) {
  Matrix a = spd_with_condition(5, 10, 3);
  const Vector b = random_vector(5, 4);
  const Vector expected = dense_cholesky(a, b).x;
  a.triangularView<Eigen::StrictlyUpper>().setConstant(1e6);
  EXPECT_LE(relative_error(dense_cholesky(a, b).x, expected), 1e-15);
}

TEST(DenseCholesky, TheFactorIsReusedAcrossRightHandSides) {
  const Matrix a = spd_with_condition(30, 100, 5);
  const DenseCholesky chol(a, 0.5);
  ASSERT_TRUE(chol.ok());
  Matrix damped = a;
  damped.diagonal().array() += 0.5;
  for (std::uint64_t seed : {6u, 7u, 8u}) {
    const Vector b = random_vector(30, seed);
    EXPECT_LE((damped * chol.solve(b).x - b).norm(), 1e-12 * b.norm());
  }
  EXPECT_LE((chol.matrix_l() * chol.matrix_l().transpose() - damped).norm(), 1e-12 * damped.norm());
}

TEST(DenseCholesky, ASingularPsdMatrixIsNotPositiveDefiniteEvenWhenLltSucceeds) {
  // Rank 5 of 30: Eigen's LLT may finish with rounding-level positive pivots.
  const Matrix j = random_matrix(5, 30, 9);
  const auto r = dense_cholesky(j.transpose() * j, random_vector(30, 10));
  EXPECT_EQ(r.status, Status::not_positive_definite);
  EXPECT_FALSE(r.x.allFinite());
}

TEST(DenseCholesky, ADampedSingularMatrixIsPositiveDefinite) {
  const Matrix j = random_matrix(5, 30, 9);
  EXPECT_EQ(dense_cholesky(j.transpose() * j / 5.0, random_vector(30, 10), 1e-4).status,
            Status::solved_rtol);
}

TEST(DenseCholesky, AnIndefiniteMatrixIsNotPositiveDefinite) {
  Vector eigenvalues(4);
  eigenvalues << -1, 1, 2, 3;
  EXPECT_EQ(dense_cholesky(with_eigenvalues(eigenvalues, 11), Vector::Ones(4)).status,
            Status::not_positive_definite);
}

TEST(DenseCholesky, ANegativePivotIsAStatusNamingTheLeadingMinorLapackStoppedAt) {
  // dpotrf's own failure (info = 3), not the pivot-size test: the third pivot is -1.
  Matrix a = Matrix::Identity(5, 5);
  a(2, 2) = -1;
  SolveResult r;
  ASSERT_NO_THROW(r = dense_cholesky(a, Vector::Ones(5)));
  EXPECT_EQ(r.status, Status::not_positive_definite);
  EXPECT_NE(r.message.find("leading minor of order 3"), std::string::npos) << r.message;
  EXPECT_FALSE(r.x.allFinite());
  // Damping that shifts every eigenvalue above zero makes it factorisable.
  EXPECT_EQ(dense_cholesky(a, Vector::Ones(5), 1.5).status, Status::solved_rtol);
}

TEST(DenseCholesky, RepeatedSolvesGiveTheSameBits) {
  const Matrix a = spd_with_condition(200, 1e4, 12);
  const Vector b = random_vector(200, 13);
  const Vector first = dense_cholesky(a, b, 1e-3).x;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(dense_cholesky(a, b, 1e-3).x == first);
}

TEST(DenseCholesky, HandlesOneByOneSystems) {
  EXPECT_DOUBLE_EQ(dense_cholesky(Matrix::Constant(1, 1, 4.0), Vector::Constant(1, 2.0)).x[0], 0.5);
  EXPECT_EQ(dense_cholesky(Matrix::Constant(1, 1, -4.0), Vector::Constant(1, 2.0)).status,
            Status::not_positive_definite);
  EXPECT_EQ(dense_cholesky(Matrix::Zero(1, 1), Vector::Constant(1, 2.0)).status,
            Status::not_positive_definite);
  EXPECT_DOUBLE_EQ(dense_cholesky(Matrix::Zero(1, 1), Vector::Constant(1, 2.0), 2.0).x[0], 1.0);
}

TEST(DenseCholesky, ZeroRightHandSideGivesZero) {
  const auto r = dense_cholesky(spd_with_condition(5, 10, 1), Vector::Zero(5));
  EXPECT_EQ(r.status, Status::zero_rhs);
  EXPECT_TRUE(r.x.isZero(0));
  EXPECT_EQ(r.stats.iterations, 0);
}

TEST(DenseCholesky, NonFiniteInputIsAStatusNamingIt) {
  Matrix a = spd_with_condition(4, 10, 1);
  Vector b = Vector::Ones(4);
  b[0] = std::numeric_limits<double>::quiet_NaN();
  auto r = dense_cholesky(a, b);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("right-hand side"), std::string::npos);
  a(3, 1) = std::numeric_limits<double>::infinity();
  r = dense_cholesky(a, Vector::Ones(4));
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("matrix A"), std::string::npos);
}

TEST(DenseCholesky, MisuseThrows) {
  EXPECT_THROW(dense_cholesky(Matrix::Ones(2, 3), Vector::Ones(2)), std::invalid_argument);
  EXPECT_THROW(dense_cholesky(Matrix::Identity(2, 2), Vector::Ones(3)), std::invalid_argument);
  EXPECT_THROW(dense_cholesky(Matrix::Identity(2, 2), Vector::Ones(2), -1e-3),
               std::invalid_argument);
  EXPECT_THROW(dense_cholesky(Matrix::Identity(2, 2), Vector::Ones(2), std::nan("")),
               std::invalid_argument);
}

}  // namespace
