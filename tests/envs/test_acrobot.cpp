// Acrobot-v1: Gym's registration and reward, wrapping and velocity bounds, the 500-step
// TimeLimit, float32-rounded seeded resets and misuse errors. (Dynamics:
// test_golden_trajectories.)

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "fisherkit/envs/acrobot.hpp"

namespace fisherkit::envs {
namespace {

using ::testing::HasSubstr;
constexpr double pi = std::numbers::pi;

template <class Call>
std::string message_of(Call&& call) {
  try {
    call();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Acrobot, HasGymsRegistration) {
  const Acrobot env;
  EXPECT_EQ(env.id(), "Acrobot-v1");
  EXPECT_EQ(env.observation_size(), 6);
  EXPECT_EQ(env.num_actions(), 3);
  EXPECT_EQ(env.max_episode_steps(), 500);
  EXPECT_EQ(env.reward_threshold(), -100.0);
  EXPECT_FALSE(env.action_bounds().has_value());
}

TEST(Acrobot, RestingWithoutTorqueIsTruncatedOnStep500) {
  Acrobot env;
  env.set_state({0, 0, 0, 0});
  double total = 0;
  for (int t = 1; t <= 500; ++t) {
    const StepResult r = env.step(1);
    total += r.reward;
    ASSERT_FALSE(r.terminated) << t;
    ASSERT_EQ(r.reward, -1.0) << t;
    ASSERT_EQ(r.truncated, t == 500) << t;
  }
  EXPECT_EQ(total, -500.0);
  EXPECT_THROW(env.step(1), std::logic_error);
  // cos(-pi/2) != 0 makes the resting acrobot drift, very slightly.
  EXPECT_NE(env.state(), (std::vector<double>{0, 0, 0, 0}));
  for (double v : env.state()) EXPECT_LT(std::abs(v), 1e-6);
}

TEST(Acrobot, PaysMinusOnePerStepAndZeroOnTheTerminatingStep) {
  // Bang-bang on the sign of dtheta2 swings the tip above the line (golden case ac04).
  Acrobot env;
  env.set_state({0, 0, 0, 0});
  double total = 0;
  StepResult r;
  int steps = 0;
  do {
    r = env.step(env.state()[3] > 0 ? 2 : 0);
    ++steps;
    total += r.reward;
    if (!r.terminated) {
      ASSERT_EQ(r.reward, -1.0);
    }
  } while (!r.terminated && !r.truncated);
  ASSERT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_EQ(steps, 73);
  EXPECT_EQ(total, -72.0);
  const std::vector<double> s = env.state();
  EXPECT_GT(-std::cos(s[0]) - std::cos(s[1] + s[0]), 1.0);
}

TEST(Acrobot, StartingAboveTheGoalLineTerminatesOnTheFirstStep) {
  Acrobot env;
  env.set_state({pi, 0, 0, 0});
  const StepResult r = env.step(1);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 0.0);
}

TEST(Acrobot, AnglesAreWrappedIntoMinusPiPi) {
  Acrobot env;
  env.set_state({3.1, -3.1, 2, -3});  // theta1 passes +pi, theta2 passes -pi in one step
  env.step(1);
  const std::vector<double> s = env.state();
  EXPECT_LT(s[0], 0) << "wrapped from above pi";
  EXPECT_GT(s[1], 0) << "wrapped from below -pi";
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(s[i], -pi);
    EXPECT_LE(s[i], pi);
  }
}

TEST(Acrobot, VelocitiesAreClampedToFourPiAndNinePi) {
  for (double sign : {1.0, -1.0}) {
    Acrobot env;
    env.set_state({0, 0, sign * 100, sign * 100});
    const StepResult r = env.step(1);
    const std::vector<double> s = env.state();
    // Far beyond the bounds, one RK4 step still lands outside them: exactly on a bound.
    EXPECT_EQ(std::abs(s[2]), 4 * pi);
    EXPECT_EQ(std::abs(s[3]), 9 * pi);
    EXPECT_EQ(r.obs[4], static_cast<float>(s[2]));
    EXPECT_EQ(r.obs[5], static_cast<float>(s[3]));
  }
}

TEST(Acrobot, PositiveTorqueAcceleratesTheSecondJointPositively) {
  Acrobot minus, plus;
  minus.set_state({0, 0, 0, 0});
  plus.set_state({0, 0, 0, 0});
  minus.step(0);
  plus.step(2);
  EXPECT_LT(minus.state()[3], 0);
  EXPECT_GT(plus.state()[3], 0);
}

TEST(Acrobot, ObservationIsCosSinOfBothAnglesAndTheVelocitiesInFloat32) {
  Acrobot env;
  env.set_state({0.3, -1.2, 0.5, -0.7});
  const std::vector<double> expected = {std::cos(0.3),  std::sin(0.3), std::cos(-1.2),
                                        std::sin(-1.2), 0.5,           -0.7};
  EXPECT_EQ(env.observation64(), expected);
  const StepResult r = env.step(2);
  const std::vector<double> obs64 = env.observation64();
  ASSERT_EQ(r.obs.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(r.obs[i], static_cast<float>(obs64[i]));
}

TEST(Acrobot, ResetDrawsFloat32ValuesFromUniformPlusMinus01) {
  Acrobot env;
  env.reset(5);
  std::vector<double> lo(4, 1), hi(4, -1);
  for (int i = 0; i < 1000; ++i) {
    const std::vector<float> obs = env.reset();
    const std::vector<double> s = env.state();
    for (int k = 0; k < 4; ++k) {
      ASSERT_GE(s[k], -0.1);
      ASSERT_LE(s[k], 0.1);
      ASSERT_EQ(static_cast<double>(static_cast<float>(s[k])), s[k]) << "rounded to float32";
      lo[k] = std::min(lo[k], s[k]);
      hi[k] = std::max(hi[k], s[k]);
    }
    ASSERT_EQ(obs[0], static_cast<float>(std::cos(s[0])));
    ASSERT_EQ(obs[4], static_cast<float>(s[2]));
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT(lo[k], -0.098);
    EXPECT_GT(hi[k], 0.098);
  }
}

TEST(Acrobot, ResetIsDeterministicPerSeed) {
  Acrobot a, b;
  EXPECT_EQ(a.reset(42), b.reset(42));
  EXPECT_EQ(a.state(), b.state());
  const std::vector<double> first = a.state();
  a.reset(43);
  EXPECT_NE(a.state(), first);
  EXPECT_EQ(a.elapsed_steps(), 0);
}

TEST(Acrobot, InvalidActionsAreRejectedWithoutSideEffects) {
  Acrobot env;
  env.set_state({0.01, 0.02, 0.03, 0.04});
  for (int a : {-1, 3}) {
    EXPECT_THROW(env.step(a), std::invalid_argument);
    EXPECT_THAT(message_of([&] { env.step(a); }), HasSubstr("valid actions are 0..2"));
  }
  EXPECT_EQ(env.state(), (std::vector<double>{0.01, 0.02, 0.03, 0.04}));
  EXPECT_NO_THROW(env.step(2));
  EXPECT_THROW(env.step(std::vector<double>{0.5}), std::logic_error);
}

TEST(Acrobot, StepBeforeResetOrAfterTheEndIsALogicError) {
  Acrobot env;
  EXPECT_THAT(message_of([&] { env.step(0); }), HasSubstr("before reset"));
  env.set_state({pi, 0, 0, 0});
  ASSERT_TRUE(env.step(1).terminated);
  EXPECT_THROW(env.step(1), std::logic_error);
  EXPECT_THAT(message_of([&] { env.step(1); }), HasSubstr("after the episode ended"));
  env.reset(1);
  EXPECT_NO_THROW(env.step(1));
}

TEST(Acrobot, SetStateRejectsWrongLengthAndNonFiniteValues) {
  Acrobot env;
  EXPECT_THROW(env.set_state({0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(env.set_state({0, 0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(env.set_state({std::numeric_limits<double>::quiet_NaN(), 0, 0, 0}),
               std::invalid_argument);
}

TEST(Acrobot, StepIntoReusesTheObservationBufferAndMatchesStep) {
  Acrobot a, b;
  a.reset(9);
  b.reset(9);
  StepResult into;
  const float* buffer = nullptr;
  for (int t = 0; t < 30; ++t) {
    a.step_into(t % 3, into);
    const StepResult r = b.step(t % 3);
    if (t == 0) buffer = into.obs.data();
    EXPECT_EQ(into.obs.data(), buffer);
    EXPECT_EQ(into.obs, r.obs);
    EXPECT_EQ(into.reward, r.reward);
    EXPECT_EQ(into.terminated, r.terminated);
  }
}

}  // namespace
}  // namespace fisherkit::envs
