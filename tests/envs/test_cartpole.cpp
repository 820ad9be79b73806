// CartPole-v0 / v1: Gym's registration, reward, strict termination on the float64 state, the
// TimeLimit, seeded resets and misuse errors. (Dynamics: test_golden_trajectories.)

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "fisherkit/envs/cartpole.hpp"

namespace fisherkit::envs {
namespace {

using ::testing::HasSubstr;

constexpr double kThetaThreshold = 12 * 2 * std::numbers::pi / 360;

/// A linear state-feedback push that balances the pole from near upright for 500 steps.
int balance(const std::vector<double>& s) {
  return 0.5 * s[0] + 1.0 * s[1] + 10.0 * s[2] + 2.0 * s[3] > 0 ? 1 : 0;
}

template <class E>
std::string message_of(E&& call) {
  try {
    call();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

struct VersionCase {
  CartPole::Version version;
  const char* id;
  int limit;
  double threshold;
};

void PrintTo(const VersionCase& c, std::ostream* os) {
  *os << c.id;
}

class CartPoleVersion : public ::testing::TestWithParam<VersionCase> {};

TEST_P(CartPoleVersion, HasGymsRegistration) {
  const CartPole env(GetParam().version);
  EXPECT_EQ(env.id(), GetParam().id);
  EXPECT_EQ(env.max_episode_steps(), GetParam().limit);
  EXPECT_EQ(env.reward_threshold(), GetParam().threshold);
  EXPECT_EQ(env.observation_size(), 4);
  EXPECT_EQ(env.num_actions(), 2);
  EXPECT_FALSE(env.action_bounds().has_value());
}

TEST_P(CartPoleVersion, BalancedEpisodeIsTruncatedExactlyOnTheLimitStep) {
  CartPole env(GetParam().version);
  env.set_state({0.01, -0.02, 0.03, 0.01});
  double total = 0;
  for (int t = 1; t <= GetParam().limit; ++t) {
    const StepResult r = env.step(balance(env.state()));
    total += r.reward;
    ASSERT_FALSE(r.terminated) << "step " << t;
    ASSERT_EQ(r.truncated, t == GetParam().limit) << "step " << t;
    ASSERT_EQ(env.elapsed_steps(), t);
  }
  EXPECT_EQ(total, GetParam().limit);
  EXPECT_THROW(env.step(0), std::logic_error);
}

TEST_P(CartPoleVersion, TerminatedAndTruncatedTogetherOnTheLimitStep) {
  // Balance for k steps, push `first` once, then `push` until the pole falls; pick a schedule
  // whose fall lands exactly on the limit step (the balanced cart rocks with period 4, hence
  // the extra first push to reach even step counts).
  const int limit = GetParam().limit;
  int found = 0;
  for (int k = limit - 60; k < limit; ++k) {
    for (int first = 0; first < 2; ++first) {
      for (int push = 0; push < 2; ++push) {
        CartPole env(GetParam().version);
        env.set_state({0.01, -0.02, 0.03, 0.01});
        StepResult r;
        for (int t = 1; t <= limit; ++t) {
          r = env.step(t <= k ? balance(env.state()) : t == k + 1 ? first : push);
          if (r.terminated || r.truncated) break;
        }
        if (r.terminated && env.elapsed_steps() == limit) {
          ++found;
          EXPECT_TRUE(r.truncated);
          EXPECT_EQ(r.reward, 1.0);
          EXPECT_THROW(env.step(1), std::logic_error);
        }
      }
    }
  }
  EXPECT_GT(found, 0) << "no balance-then-fall schedule ends exactly on step " << limit;
}

INSTANTIATE_TEST_SUITE_P(
    Gym, CartPoleVersion,
    ::testing::Values(VersionCase{CartPole::Version::v0, "CartPole-v0", 200, 195.0},
                      VersionCase{CartPole::Version::v1, "CartPole-v1", 500, 475.0}),
    [](const auto& info) { return info.param.version == CartPole::Version::v0 ? "v0" : "v1"; });

TEST(CartPole, PaysOneOnEveryStepIncludingTheTerminatingOne) {
  CartPole env;
  env.set_state({0, 0, 0, 0});
  StepResult r;
  int steps = 0;
  do {
    r = env.step(1);
    ++steps;
    EXPECT_EQ(r.reward, 1.0);
  } while (!r.terminated);
  EXPECT_EQ(steps, 9);  // the golden cp01 case: all pushes right from rest
  EXPECT_LT(env.state()[2], -kThetaThreshold);
}

TEST(CartPole, ThetaExactlyAtTheThresholdIsNotTerminal) {
  for (double theta : {kThetaThreshold, -kThetaThreshold}) {
    CartPole env;
    env.set_state({0, 0, theta, 0});  // theta' = theta + tau * 0 = theta exactly
    const StepResult r = env.step(0);
    EXPECT_EQ(env.state()[2], theta);
    EXPECT_FALSE(r.terminated) << theta;
  }
}

TEST(CartPole, XExactlyAtTheThresholdIsNotTerminalAndOneUlpBeyondIs) {
  for (double x : {2.4, -2.4}) {
    CartPole env;
    env.set_state({x, 0, 0, 0});
    EXPECT_FALSE(env.step(1).terminated) << x;
    EXPECT_EQ(env.state()[0], x);
    env.set_state({std::nextafter(x, 2 * x), 0, 0, 0});
    EXPECT_TRUE(env.step(1).terminated) << x;
  }
}

TEST(CartPole, TerminationIsTestedOnTheDoubleStateNotTheFloatObservation) {
  // float32(2.4) > 2.4 as a double: a float32 state would wrongly keep going at x = 2.4.
  ASSERT_GT(static_cast<double>(2.4f), 2.4);
  CartPole env;
  env.set_state({2.4, 0, 0, 0});
  const StepResult r = env.step(0);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.obs[0], 2.4f);
}

TEST(CartPole, ObservationIsTheFloat32CastOfTheState) {
  CartPole env;
  env.set_state({0.1, -0.2, 0.03, 0.4});
  const StepResult r = env.step(1);
  const std::vector<double> s = env.state();
  ASSERT_EQ(r.obs.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.obs[i], static_cast<float>(s[i]));
  EXPECT_EQ(env.observation64(), s);
}

TEST(CartPole, ActionZeroPushesLeftAndOnePushesRight) {
  CartPole left, right;
  left.set_state({0, 0, 0, 0});
  right.set_state({0, 0, 0, 0});
  left.step(0);
  right.step(1);
  EXPECT_LT(left.state()[1], 0);
  EXPECT_GT(right.state()[1], 0);
  EXPECT_EQ(left.state()[1], -right.state()[1]);
}

TEST(CartPole, ResetDrawsEachComponentFromUniformPlusMinus005) {
  CartPole env;
  std::vector<double> lo(4, 1), hi(4, -1), sum(4, 0);
  const int n = 2000;
  env.reset(11);
  for (int i = 0; i < n; ++i) {
    const std::vector<float> obs = env.reset();
    const std::vector<double> s = env.state();
    for (int k = 0; k < 4; ++k) {
      ASSERT_GE(s[k], -0.05);
      ASSERT_LT(s[k], 0.05);
      ASSERT_EQ(obs[k], static_cast<float>(s[k]));
      lo[k] = std::min(lo[k], s[k]);
      hi[k] = std::max(hi[k], s[k]);
      sum[k] += s[k];
    }
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT(lo[k], -0.049);
    EXPECT_GT(hi[k], 0.049);
    EXPECT_NEAR(sum[k] / n, 0.0, 0.003);  // sd of the mean: 0.0289 / sqrt(2000) = 0.00065
  }
  EXPECT_EQ(env.elapsed_steps(), 0);
}

TEST(CartPole, ResetIsDeterministicPerSeed) {
  CartPole a, b;
  EXPECT_EQ(a.reset(42), b.reset(42));
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.reset(), b.reset()) << "an unseeded reset continues the same engine";
  const std::vector<double> second = a.state();
  a.reset(42);
  const std::vector<double> first = a.state();
  EXPECT_NE(first, second);
  b.reset(43);
  EXPECT_NE(b.state(), first);
}

TEST(CartPole, InvalidActionsAreRejectedWithoutSideEffects) {
  CartPole env;
  env.set_state({0.01, 0.02, 0.03, 0.04});
  for (int a : {-1, 2, 7}) {
    EXPECT_THROW(env.step(a), std::invalid_argument);
    EXPECT_THAT(message_of([&] { env.step(a); }), HasSubstr("invalid action " + std::to_string(a)));
  }
  EXPECT_EQ(env.state(), (std::vector<double>{0.01, 0.02, 0.03, 0.04}));
  EXPECT_EQ(env.elapsed_steps(), 0);
  EXPECT_NO_THROW(env.step(1));
}

TEST(CartPole, ContinuousActionsAreALogicError) {
  CartPole env;
  env.reset(1);
  EXPECT_THROW(env.step(std::vector<double>{1.0}), std::logic_error);
}

TEST(CartPole, StepAfterTheEpisodeEndedIsALogicErrorUntilReset) {
  CartPole env;
  env.set_state({0, 0, 0.2, 2});
  ASSERT_TRUE(env.step(1).terminated);
  EXPECT_THROW(env.step(1), std::logic_error);
  EXPECT_THAT(message_of([&] { env.step(1); }), HasSubstr("after the episode ended"));
  env.reset(3);
  EXPECT_NO_THROW(env.step(1));
}

TEST(CartPole, StepBeforeResetIsALogicError) {
  CartPole env;
  EXPECT_THROW(env.step(0), std::logic_error);
  EXPECT_THAT(message_of([&] { env.step(0); }), HasSubstr("before reset"));
}

TEST(CartPole, SetStateRejectsWrongLengthAndNonFiniteValues) {
  CartPole env;
  EXPECT_THROW(env.set_state({0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(env.set_state({0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(env.set_state({0, std::numeric_limits<double>::quiet_NaN(), 0, 0}),
               std::invalid_argument);
  EXPECT_THROW(env.set_state({0, 0, std::numeric_limits<double>::infinity(), 0}),
               std::invalid_argument);
}

TEST(CartPole, StepIntoReusesTheObservationBufferAndMatchesStep) {
  CartPole a, b;
  a.reset(9);
  b.reset(9);
  StepResult into;
  const float* buffer = nullptr;
  for (int t = 0; t < 50; ++t) {
    const int action = t % 3 == 0 ? 0 : 1;
    a.step_into(action, into);
    const StepResult r = b.step(action);
    if (t == 0) buffer = into.obs.data();
    EXPECT_EQ(into.obs.data(), buffer) << "no reallocation, step " << t;
    EXPECT_EQ(into.obs, r.obs);
    EXPECT_EQ(into.reward, r.reward);
    EXPECT_EQ(into.terminated, r.terminated);
    EXPECT_EQ(into.truncated, r.truncated);
    if (r.terminated) break;
  }
}

TEST(CartPole, AdvanceIsTheStepWithoutBookkeeping) {
  CartPole env;
  env.set_state({0.1, 0.2, -0.1, 0.3});
  CartPole::State s = {0.1, 0.2, -0.1, 0.3};
  const bool terminated = CartPole::advance(s, 0);
  EXPECT_EQ(env.step(0).terminated, terminated);
  EXPECT_EQ(env.state(), std::vector<double>(s.begin(), s.end()));
}

}  // namespace
}  // namespace fisherkit::envs
