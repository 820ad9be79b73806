// The eigendecomposition ground truth: extreme eigenvalues, condition number, min-length solutions.
#include "fisherkit/solvers/symmetric_eigen.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

TEST(SymmetricEigen, RecoversKnownEigenvaluesAndCondition) {
  Vector eigenvalues(5);
  eigenvalues << 0.5, 1, 2, 4, 8;
  const SymmetricEigen eig(with_eigenvalues(eigenvalues, 1));
  ASSERT_TRUE(eig.ok());
  EXPECT_NEAR(eig.lambda_min(), 0.5, 1e-14);
  EXPECT_NEAR(eig.lambda_max(), 8.0, 1e-13);
  EXPECT_NEAR(eig.condition_number(), 16.0, 1e-12);
  EXPECT_NEAR(eig.condition_number(0.5), 8.5 / 1.0, 1e-12);
  EXPECT_EQ(eig.rank(), 5);
}

TEST(SymmetricEigen, SingularConsistentSystemGivesThePseudoinverseSolution) {
  Vector eigenvalues(6);
  eigenvalues << 0, 0, 1, 2, 3, 5;
  const Matrix a = with_eigenvalues(eigenvalues, 2);
  const Vector b = a * random_vector(6, 3);  // in the range of A
  const auto r = eigen_solve(a, b);
  EXPECT_EQ(r.status, Status::solved_rtol) << r.message;
  const Matrix pinv = a.completeOrthogonalDecomposition().pseudoInverse();
  EXPECT_LE(relative_error(r.x, pinv * b), 1e-12);
  EXPECT_EQ(SymmetricEigen(a).rank(), 4);
  EXPECT_EQ(SymmetricEigen(a).condition_number(), std::numeric_limits<double>::infinity());
}

TEST(SymmetricEigen, SingularInconsistentSystemGivesTheMinimumLengthLeastSquaresSolution) {
  Vector eigenvalues(6);
  eigenvalues << 0, -1, 1, 2, 3, 5;  // indefinite and singular
  const Matrix a = with_eigenvalues(eigenvalues, 4);
  const Vector b = random_vector(6, 5);
  const auto r = eigen_solve(a, b);
  EXPECT_EQ(r.status, Status::least_squares_rtol) << r.message;
  const Matrix pinv = a.completeOrthogonalDecomposition().pseudoInverse();
  EXPECT_LE(relative_error(r.x, pinv * b), 1e-12);
  EXPECT_LE((a * (b - a * r.x)).norm(), 1e-12 * b.norm());  // normal equations hold
  EXPECT_GT(r.stats.true_residual_norm, 0.1);
}

TEST(SymmetricEigen, TheOneDecompositionServesEveryDamping) {
  const Matrix j = random_matrix(6, 20, 6);
  const Matrix a = j.transpose() * j / 6.0;
  const SymmetricEigen eig(a);
  const Vector b = random_vector(20, 7);
  for (double d : {1e-3, 1e-1, 1.0}) {
    Matrix damped = a;
    damped.diagonal().array() += d;
    const auto r = eig.solve(b, d);
    EXPECT_EQ(r.status, Status::solved_rtol);
    EXPECT_LE((damped * r.x - b).norm(), 1e-11 * b.norm() / d);
  }
  EXPECT_EQ(eig.rank(0.0), 6);
  EXPECT_EQ(eig.rank(1e-3), 20);
}

TEST(SymmetricEigen, ARightHandSideThatIsAnEigenvector) {
  Vector eigenvalues(4);
  eigenvalues << 1, 2, 3, 4;
  const SymmetricEigen eig(with_eigenvalues(eigenvalues, 8));
  const Vector v = eig.eigenvectors().col(2);
  EXPECT_LE((eig.solve(v).x - v / 3.0).norm(), 1e-14);
}

TEST(SymmetricEigen, OneByOneZeroRhsAndNonFiniteInput) {
  EXPECT_DOUBLE_EQ(eigen_solve(Matrix::Constant(1, 1, -2.0), Vector::Constant(1, 1.0)).x[0], -0.5);
  const auto zero = eigen_solve(Matrix::Zero(1, 1), Vector::Constant(1, 1.0));
  EXPECT_EQ(zero.status, Status::least_squares_rtol);
  EXPECT_EQ(zero.x[0], 0.0);
  EXPECT_EQ(eigen_solve(Matrix::Identity(3, 3), Vector::Zero(3)).status, Status::zero_rhs);
  Matrix a = Matrix::Identity(3, 3);
  a(0, 2) = a(2, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(eigen_solve(a, Vector::Ones(3)).status, Status::non_finite);
  Vector b = Vector::Ones(3);
  b[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(eigen_solve(Matrix::Identity(3, 3), b).status, Status::non_finite);
}

TEST(SymmetricEigen, ANonFiniteMatrixLeavesNoEigenvaluesToMistakeForNumbers) {
  Matrix a = Matrix::Identity(4, 4);
  a(3, 1) = std::numeric_limits<double>::infinity();
  const SymmetricEigen eig(a);
  EXPECT_EQ(eig.status(), Status::non_finite);
  EXPECT_TRUE(std::isnan(eig.lambda_min()));
  EXPECT_TRUE(std::isnan(eig.lambda_max()));
  EXPECT_EQ(eig.eigenvectors().rows(), 4);
  EXPECT_FALSE(eig.eigenvectors().allFinite());
}

TEST(SymmetricEigen, ReadsOnlyTheLowerTriangle) {
  Vector eigenvalues(4);
  eigenvalues << -1, 0.5, 2, 3;
  Matrix a = with_eigenvalues(eigenvalues, 5);
  a.triangularView<Eigen::StrictlyUpper>().setConstant(1e6);
  const SymmetricEigen eig(a);
  ASSERT_TRUE(eig.ok()) << eig.message();
  EXPECT_LE((eig.eigenvalues() - eigenvalues).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(SymmetricEigen, MisuseThrows) {
  EXPECT_THROW(SymmetricEigen(Matrix::Ones(2, 3)), std::invalid_argument);
  EXPECT_THROW(eigen_solve(Matrix::Identity(2, 2), Vector::Ones(3)), std::invalid_argument);
  EXPECT_THROW(eigen_solve(Matrix::Identity(2, 2), Vector::Ones(2), -1.0), std::invalid_argument);
}

}  // namespace
