#include "fisherkit/agent/adam.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

using fisherkit::agent::Adam;

// Two steps worked by hand with TensorFlow's update (ε outside the bias correction).
TEST(Adam, TwoStepsMatchAHandComputation) {
  Adam adam(2);
  Eigen::VectorXd theta(2), g(2);
  theta << 1.0, -2.0;
  g << 0.5, -4.0;
  const double lr = 0.1;
  adam.step(theta, g, lr);
  // t = 1: m = 0.1 g, v = 0.001 g², α₁ = 0.1 √0.001 / 0.1 = √0.001,
  // step = α₁ m / (√v + ε) = √0.001 · 0.1 g / (√0.001 |g| + 1e-8).
  const double a1 = std::sqrt(0.001);
  EXPECT_NEAR(theta[0], 1.0 - a1 * 0.05 / (a1 * 0.5 + 1e-8), 1e-15);
  EXPECT_NEAR(theta[1], -2.0 - a1 * (-0.4) / (a1 * 4.0 + 1e-8), 1e-15);
  EXPECT_EQ(adam.steps(), 1);
  EXPECT_NEAR(adam.first_moment()[0], 0.05, 1e-16);
  EXPECT_NEAR(adam.second_moment()[1], 0.016, 1e-16);

  const Eigen::VectorXd before = theta;
  Eigen::VectorXd g2(2);
  g2 << -1.0, 2.0;
  adam.step(theta, g2, lr);
  // t = 2: m = 0.9 m₁ + 0.1 g₂, v = 0.999 v₁ + 0.001 g₂², α₂ = 0.1 √(1 − 0.999²) / (1 − 0.81).
  const double m0 = 0.9 * 0.05 + 0.1 * -1.0, v0 = 0.999 * 0.00025 + 0.001 * 1.0;
  const double m1 = 0.9 * -0.4 + 0.1 * 2.0, v1 = 0.999 * 0.016 + 0.001 * 4.0;
  const double a2 = 0.1 * std::sqrt(1 - 0.999 * 0.999) / (1 - 0.9 * 0.9);
  EXPECT_NEAR(theta[0], before[0] - a2 * m0 / (std::sqrt(v0) + 1e-8), 1e-15);
  EXPECT_NEAR(theta[1], before[1] - a2 * m1 / (std::sqrt(v1) + 1e-8), 1e-15);
}

TEST(Adam, FirstStepMovesEachCoordinateByAboutTheLearningRate) {
  Adam adam(3);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(3), g(3);
  g << 0.5, -7.0, 300.0;
  adam.step(theta, g, 1e-3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(theta[i]), 1e-3, 1e-9);  // |m̂ / √v̂| = 1 at t = 1
}

TEST(Adam, SaveLoadRoundTrips) {
  Adam a(2);
  Eigen::VectorXd t(2), g(2);
  t << 1, 2;
  g << 0.3, -0.1;
  a.step(t, g, 0.01);
  std::stringstream ss;
  a.save(ss);
  Adam b(2);
  b.load(ss);
  Eigen::VectorXd ta = t, tb = t;
  a.step(ta, g, 0.01);
  b.step(tb, g, 0.01);
  EXPECT_EQ(ta, tb);
}

// The step count is the exponent of the bias correction and is counted on: a negative one, or one
// at the end of its range, is a corrupt checkpoint.
TEST(Adam, LoadRefusesANegativeOrOverflowingStepCountAndKeepsItsState) {
  for (const std::int64_t t : {std::int64_t{-1}, std::numeric_limits<std::int64_t>::max()}) {
    Adam a(2);
    std::stringstream ss;
    a.save(ss);
    std::string bytes = ss.str();
    std::memcpy(bytes.data(), &t, sizeof t);
    Adam b(2);
    Eigen::VectorXd theta(2), g(2);
    theta << 1, 2;
    g << 0.3, -0.1;
    b.step(theta, g, 0.01);
    std::stringstream in(bytes);
    EXPECT_THROW(b.load(in), std::runtime_error) << t;
    EXPECT_EQ(b.steps(), 1) << t;
  }
}

TEST(Adam, MisuseIsAnError) {
  EXPECT_THROW(Adam(0), std::invalid_argument);
  Adam a(2);
  Eigen::VectorXd t(3), g(3);
  EXPECT_THROW(a.step(t, g, 0.1), std::invalid_argument);
}
