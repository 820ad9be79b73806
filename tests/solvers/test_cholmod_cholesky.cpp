// CHOLMOD: s JᵀJ + d I straight from J with one symbolic analysis, and A + d I from a matrix.
#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

TEST(CholmodCholesky, FactorFormMatchesDenseCholeskyAcrossADampingSweep) {
  const Matrix j = random_matrix(24, 80, 1);
  const Vector b = random_vector(80, 2);
  auto chol = CholmodCholesky::from_factor(j);
  EXPECT_EQ(chol.size(), 80);
  for (double d : {1e-4, 1e-2, 1.0, 1e-2}) {
    SCOPED_TRACE(d);
    const auto r = chol.solve(b, d);
    ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
    const auto reference = dense_cholesky(fisher_matrix(j, 1.0 / 24, d), b);
    EXPECT_LE(relative_error(r.x, reference.x), 1e-10);
  }
  EXPECT_EQ(chol.factorizations(), 4);
  chol.solve(random_vector(80, 3), 1e-2);  // same damping: the factor is reused
  EXPECT_EQ(chol.factorizations(), 4);
}

TEST(CholmodCholesky, FactorFormTakesAnExplicitScaleAndSparseFactors) {
  Matrix j = random_matrix(10, 30, 4);
  j = (j.array().abs() > 1.0).select(j, 0.0);  // about two thirds zeros
  const Vector b = random_vector(30, 5);
  auto chol = CholmodCholesky::from_factor(Eigen::SparseMatrix<double>(j.sparseView()), 2.0);
  const auto r = chol.solve(b, 0.3);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE(relative_error(r.x, dense_cholesky(fisher_matrix(j, 2.0, 0.3), b).x), 1e-10);
}

TEST(CholmodCholesky, SymmetricFormMatchesDenseCholesky) {
  const Matrix a = spd_with_condition(40, 1e6, 6);
  const Vector b = random_vector(40, 7);
  auto chol = CholmodCholesky::from_symmetric(a);
  for (double d : {0.0, 1e-3}) {
    const auto r = chol.solve(b, d);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LE(relative_error(r.x, dense_cholesky(a, b, d).x), 1e-9);
  }
}

TEST(CholmodCholesky, SparseSymmetricTridiagonal) {
  const int n = 200;
  Eigen::SparseMatrix<double> a(n, n);
  for (int i = 0; i < n; ++i) {
    a.insert(i, i) = 2.0;
    if (i + 1 < n) a.insert(i + 1, i) = -1.0;
  }
  const Vector b = random_vector(n, 8);
  auto chol = CholmodCholesky::from_symmetric(a);
  const auto r = chol.solve(b, 0.0);
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::SparseMatrix<double> full = a.selfadjointView<Eigen::Lower>();
  EXPECT_LE((full * r.x - b).norm(), 1e-10 * b.norm());
}

TEST(CholmodCholesky, UndampedRankDeficientFactorIsNotPositiveDefinite) {
  const Matrix j = random_matrix(8, 40, 9);  // JᵀJ has rank 8 of 40
  auto chol = CholmodCholesky::from_factor(j);
  const auto r = chol.solve(random_vector(40, 10), 0.0);
  EXPECT_EQ(r.status, Status::not_positive_definite);
  EXPECT_FALSE(r.x.allFinite());
  EXPECT_TRUE(chol.solve(random_vector(40, 10), 1e-3).ok());  // damping repairs it
}

TEST(CholmodCholesky, IndefiniteAndSingularMatricesAreNotPositiveDefinite) {
  Vector eigenvalues(4);
  eigenvalues << -1, 1, 2, 3;
  auto indefinite = CholmodCholesky::from_symmetric(with_eigenvalues(eigenvalues, 11));
  EXPECT_EQ(indefinite.solve(Vector::Ones(4)).status, Status::not_positive_definite);
  eigenvalues << 0, 1, 2, 3;
  auto singular = CholmodCholesky::from_symmetric(with_eigenvalues(eigenvalues, 12));
  EXPECT_EQ(singular.solve(Vector::Ones(4)).status, Status::not_positive_definite);
}

TEST(CholmodCholesky, ZeroRightHandSideAndNonFiniteInput) {
  auto chol = CholmodCholesky::from_symmetric(spd_with_condition(5, 10, 1));
  EXPECT_EQ(chol.solve(Vector::Zero(5)).status, Status::zero_rhs);
  Vector b = Vector::Ones(5);
  b[4] = std::numeric_limits<double>::quiet_NaN();
  const auto r = chol.solve(b);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("right-hand side"), std::string::npos);

  Matrix a = spd_with_condition(5, 10, 1);
  a(3, 1) = a(1, 3) = std::numeric_limits<double>::quiet_NaN();
  auto bad = CholmodCholesky::from_symmetric(a);
  EXPECT_EQ(bad.solve(Vector::Ones(5)).status, Status::non_finite);
  Matrix j = random_matrix(3, 5, 2);
  j(1, 1) = std::numeric_limits<double>::infinity();
  auto bad_factor = CholmodCholesky::from_factor(j);
  const auto rf = bad_factor.solve(Vector::Ones(5), 1.0);
  EXPECT_EQ(rf.status, Status::non_finite);
  EXPECT_NE(rf.message.find("factor J"), std::string::npos);
}

TEST(CholmodCholesky, MisuseThrows) {
  EXPECT_THROW(CholmodCholesky::from_symmetric(Matrix::Ones(2, 3)), std::invalid_argument);
  auto chol = CholmodCholesky::from_symmetric(Matrix::Identity(3, 3));
  EXPECT_THROW(chol.solve(Vector::Ones(2)), std::invalid_argument);
  EXPECT_THROW(chol.solve(Vector::Ones(3), -1.0), std::invalid_argument);
}

TEST(CholmodCholesky, IsMovable) {
  auto a = CholmodCholesky::from_symmetric(Matrix::Identity(3, 3) * 2.0);
  CholmodCholesky b = std::move(a);
  EXPECT_DOUBLE_EQ(b.solve(Vector::Ones(3)).x[1], 0.5);
}

}  // namespace
