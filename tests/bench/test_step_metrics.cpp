// The angle and residual the study reports for every step.
#include "fisherkit/bench/step_metrics.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace fisherkit::bench {
namespace {

Eigen::VectorXd random_vector(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = normal(rng);
  return v;
}

TEST(AngleBetween, IsZeroForParallelVectorsOfAnyLength) {
  const Eigen::VectorXd a = random_vector(450, 1);
  EXPECT_EQ(angle_between(a, 4.0 * a), 0.0);    // a power of two scales exactly
  EXPECT_LT(angle_between(a, 3.5 * a), 1e-15);  // otherwise only rounding is left
}

TEST(AngleBetween, IsPiForOppositeVectors) {
  const Eigen::VectorXd a = random_vector(20, 2);
  EXPECT_NEAR(angle_between(a, -a), std::numbers::pi, 1e-15);
}

TEST(AngleBetween, IsHalfPiForOrthogonalVectors) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(3), b = Eigen::VectorXd::Zero(3);
  a[0] = 2;
  b[2] = 1e-3;
  EXPECT_NEAR(angle_between(a, b), std::numbers::pi / 2, 1e-15);
}

// arccos(â · b̂) reads 0 below about 1e-8 rad; the atan2 form keeps full relative accuracy.
TEST(AngleBetween, KeepsRelativeAccuracyForTinyAngles) {
  for (double angle : {1e-3, 1e-6, 1e-9, 1e-12}) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(2), b(2);
    a[0] = 1;
    b << std::cos(angle), std::sin(angle);
    EXPECT_NEAR(angle_between(a, 7 * b), angle, 1e-14 * angle) << angle;
  }
}

TEST(AngleBetween, ZeroVectors) {
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(4);
  EXPECT_EQ(angle_between(z, z), 0.0);
  EXPECT_TRUE(std::isnan(angle_between(z, random_vector(4, 3))));
}

TEST(AngleBetween, NonFiniteInputGivesNan) {
  Eigen::VectorXd a = random_vector(4, 4);
  Eigen::VectorXd b = a;
  b[1] = std::nan("");
  EXPECT_TRUE(std::isnan(angle_between(a, b)));
}

TEST(AngleBetween, RejectsMismatchedSizes) {
  EXPECT_THROW(angle_between(random_vector(3, 5), random_vector(4, 5)), std::invalid_argument);
}

TEST(RelativeResidual, IsZeroForTheExactSolutionAndScalesWithG) {
  const Eigen::MatrixXd j = Eigen::MatrixXd::Random(8, 5);
  const Eigen::MatrixXd f = j.transpose() * j / 8;
  const double d = 0.5;
  const Eigen::VectorXd g = random_vector(5, 6);
  const Eigen::MatrixXd a = f + d * Eigen::MatrixXd::Identity(5, 5);
  const Eigen::VectorXd x = a.ldlt().solve(g);
  EXPECT_LT(relative_residual(f, d, x, g), 1e-14);
  // x = 0 leaves the whole of g.
  EXPECT_DOUBLE_EQ(relative_residual(f, d, Eigen::VectorXd::Zero(5), g), 1.0);
  EXPECT_THROW(relative_residual(f, d, x, random_vector(4, 7)), std::invalid_argument);
}

}  // namespace
}  // namespace fisherkit::bench
