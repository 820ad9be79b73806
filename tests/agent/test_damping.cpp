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

TEST(LmDamping, NeverRisesAboveItsCeiling) {
  LmDampingOptions o;
  o.max = 100.0;
  EXPECT_DOUBLE_EQ(lm_update_damping(80.0, 0.1, o), 100.0);               // 120 clamped
  EXPECT_DOUBLE_EQ(lm_update_damping(100.0, 0.1, o), 100.0);              // held there
  EXPECT_DOUBLE_EQ(lm_update_damping(100.0, 0.9, o), 100.0 * 2.0 / 3.0);  // and free to fall
}

TEST(LmDamping, StepsThatNoLongerChangeTheLossLeaveTheDampingFinite) {
  // Once α x is below the parameters' resolution L_new = L_old, ρ = 0 on every update and natSGD's
  // rule would multiply d by 3/2 until it overflowed (about 1,750 updates from d = 6).
  double d = 6.0;
  for (int update = 0; update < 5000; ++update)
    d = lm_update_damping(d, lm_rho(1.0, 1.0, 1e-3, 2.0));
  EXPECT_TRUE(std::isfinite(d));
  EXPECT_DOUBLE_EQ(d, LmDampingOptions{}.max);
}
