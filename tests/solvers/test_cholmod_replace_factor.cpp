// CholmodCholesky::replace_factor: new values of J under the symbolic analysis already done, as
// the inversion study uses it from one update to the next.
#include "fisherkit/solvers/cholmod_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <limits>
#include <stdexcept>

namespace fisherkit::solvers {
namespace {

Vector dense_solve(const Matrix& j, double scale, const Vector& b, double d) {
  Matrix a = scale * j.transpose() * j;
  a.diagonal().array() += d;
  return a.llt().solve(b);
}

TEST(CholmodReplaceFactor, ReusesTheAnalysisAndSolvesTheNewSystem) {
  const Matrix j1 = Matrix::Random(24, 10);
  const Matrix j2 = Matrix::Random(24, 10);
  const Vector b = Vector::Random(10);
  CholmodCholesky chol = CholmodCholesky::from_factor(j1, 0.125);
  const SolveResult r1 = chol.solve(b, 0.5);
  ASSERT_TRUE(r1.ok());
  EXPECT_TRUE(chol.replace_factor(j2, 0.125));
  const SolveResult r2 = chol.solve(b, 0.5);  // the same damping must still refactorise
  ASSERT_TRUE(r2.ok());
  const Vector want = dense_solve(j2, 0.125, b, 0.5);
  EXPECT_LT((r2.x - want).norm(), 1e-12 * want.norm());
  EXPECT_EQ(chol.factorizations(), 2);
}

TEST(CholmodReplaceFactor, ANonzeroOutsideThePatternIsAnalysedAfresh) {
  Matrix j1 = Matrix::Random(12, 6);
  j1.col(2).setZero();
  const Matrix j2 = Matrix::Random(12, 6);
  const Vector b = Vector::Random(6);
  CholmodCholesky chol = CholmodCholesky::from_factor(j1);
  EXPECT_FALSE(chol.replace_factor(j2));
  const SolveResult r = chol.solve(b, 0.1);
  ASSERT_TRUE(r.ok());
  const Vector want = dense_solve(j2, 1.0 / 12, b, 0.1);
  EXPECT_LT((r.x - want).norm(), 1e-12 * want.norm());
}

TEST(CholmodReplaceFactor, NonFiniteValuesAreReported) {
  const Matrix j1 = Matrix::Random(8, 4);
  Matrix j2 = j1;
  j2(3, 1) = std::numeric_limits<double>::quiet_NaN();
  CholmodCholesky chol = CholmodCholesky::from_factor(j1);
  chol.replace_factor(j2);
  EXPECT_EQ(chol.solve(Vector::Ones(4), 1.0).status, Status::non_finite);
}

TEST(CholmodReplaceFactor, MisuseThrows) {
  CholmodCholesky chol = CholmodCholesky::from_factor(Matrix::Random(8, 4));
  EXPECT_THROW(chol.replace_factor(Matrix::Random(8, 5)), std::invalid_argument);
  EXPECT_THROW(chol.replace_factor(Matrix::Random(7, 4)), std::invalid_argument);
  Matrix a = Matrix::Identity(4, 4);
  CholmodCholesky sym = CholmodCholesky::from_symmetric(a);
  EXPECT_THROW(sym.replace_factor(Matrix::Random(8, 4)), std::invalid_argument);
}

}  // namespace
}  // namespace fisherkit::solvers
