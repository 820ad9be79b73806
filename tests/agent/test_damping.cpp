#include "fisherkit/agent/damping.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace fisherkit::agent;

TEST(LmDamping, RhoIsActualOverFirstOrderPredictedChange) {
  // L drops from 2.0 to 1.5 with α = 0.1 and g·x = 10: predicted −1, actual −0.5, ρ = 0.5.
  EXPECT_DOUBLE_EQ(lm_rho(2.0, 1.5, 0.1, 10.0), 0.5);
  EXPECT_TRUE(std::isnan(lm_rho(2.0, 1.5, 0.1, 0.0)));
}

TEST(LmDamping, PoorAgreementIncreasesByThreeHalves) {
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, 0.1), 9.0);
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, -3.0), 9.0);  // the loss rose
}

TEST(LmDamping, GoodAgreementDecreasesByTwoThirds) {
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, 0.9), 4.0);
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, 5.0), 4.0);
}

TEST(LmDamping, MiddleBandAndBoundariesLeaveItUnchanged) {
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, 0.5), 6.0);
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, 0.25), 6.0);
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, 0.75), 6.0);
  EXPECT_DOUBLE_EQ(lm_update_damping(6.0, std::nan("")), 6.0);
}

TEST(LmDamping, GuardsAtZeroAndAtTheLowerLimit) {
  EXPECT_DOUBLE_EQ(lm_update_damping(0.0, 0.1), 1e-5);  // d ≤ 0 with poor agreement → 1e-5
  EXPECT_DOUBLE_EQ(lm_update_damping(-1.0, 0.1), 1e-5);
  EXPECT_DOUBLE_EQ(lm_update_damping(1e-4, 0.9), 1e-4);  // not above 1e-4: not decreased
  EXPECT_DOUBLE_EQ(lm_update_damping(1.5e-4, 0.9), 1e-4);
}
