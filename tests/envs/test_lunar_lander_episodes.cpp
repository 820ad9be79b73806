// LunarLander episodes through the public Env interface: registration, how episodes end (crash,
// leaving the screen, coming to rest, the 1000-step limit), misuse errors, and determinism.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "fisherkit/envs/env.hpp"
#include "fisherkit/envs/lunar_lander.hpp"
#include "fisherkit/envs/lunar_lander_heuristic.hpp"

namespace fisherkit::envs {
namespace {

TEST(LunarRegistry, BothVersionsAreRegisteredWithGymsLimitAndThreshold) {
  const std::unique_ptr<Env> discrete = make("LunarLander-v2");
  EXPECT_EQ(discrete->id(), "LunarLander-v2");
  EXPECT_EQ(discrete->observation_size(), 8);
  EXPECT_EQ(discrete->num_actions(), 4);
  EXPECT_FALSE(discrete->action_bounds().has_value());
  EXPECT_EQ(discrete->max_episode_steps(), 1000);
  EXPECT_DOUBLE_EQ(discrete->reward_threshold(), 200.0);

  const std::unique_ptr<Env> continuous = make("LunarLanderContinuous-v2");
  EXPECT_EQ(continuous->id(), "LunarLanderContinuous-v2");
  EXPECT_EQ(continuous->observation_size(), 8);
  EXPECT_EQ(continuous->num_actions(), 0);
  ASSERT_TRUE(continuous->action_bounds().has_value());
  EXPECT_EQ(continuous->action_bounds()->low, (std::vector<double>{-1, -1}));
  EXPECT_EQ(continuous->action_bounds()->high, (std::vector<double>{1, 1}));
  EXPECT_EQ(continuous->max_episode_steps(), 1000);
  EXPECT_DOUBLE_EQ(continuous->reward_threshold(), 200.0);
}

// Runs until the episode ends; returns the last step.
template <class Policy>
StepResult run(Env& env, std::vector<float> obs, Policy policy, int* steps = nullptr) {
  StepResult r;
  int t = 0;
  do {
    r = env.step(policy(obs, t));
    obs = r.obs;
    ++t;
  } while (!r.terminated && !r.truncated);
  if (steps) *steps = t;
  return r;
}

TEST(LunarEpisode, FallingWithTheEnginesOffCrashesTheHull) {
  LunarLander env;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const StepResult r = run(env, env.reset(seed), [](const auto&, int) { return 0; });
    EXPECT_TRUE(r.terminated) << seed;
    EXPECT_FALSE(r.truncated) << seed;
    EXPECT_DOUBLE_EQ(r.reward, -100.0) << seed;
    EXPECT_TRUE(env.info().game_over) << seed;
    EXPECT_FALSE(env.running());
  }
}

TEST(LunarEpisode, LeavingTheScreenSidewaysEndsWithMinus100) {
  // Tilt clockwise with the right engine, then thrust: the lander flies off to the right.
  LunarLander env;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const StepResult r =
        run(env, env.reset(seed), [](const auto&, int t) { return t < 10 ? 3 : 2; });
    EXPECT_TRUE(r.terminated) << seed;
    EXPECT_DOUBLE_EQ(r.reward, -100.0) << seed;
    EXPECT_FALSE(env.info().game_over) << seed;
    EXPECT_GE(std::abs(env.observation64()[0]), 1.0) << seed;
  }
}

TEST(LunarEpisode, ComingToRestEndsWithPlus100AndTheLanderAsleep) {
  LunarLander env({.continuous = true});
  const StepResult r = run(env, env.reset(0), [](const std::vector<float>& obs, int) {
    return lunar_heuristic_continuous(obs);
  });
  EXPECT_TRUE(r.terminated);
  EXPECT_DOUBLE_EQ(r.reward, 100.0);
  EXPECT_FALSE(env.info().awake);
  // At least one leg reads "down". Both need not: the contact flag is a boolean, so a leg resting
  // across the chunk boundary at x = 10 reads 0 once its contact with one of the edges ends (the
  // quirk Gym has, kept here; this very episode ends that way).
  EXPECT_GE(r.obs[6] + r.obs[7], 1.0f);
}

// Holds the lander at s1 = 0.5 above the pad (the heuristic's attitude loop, a higher hover
// target), so the episode can only end by the time limit.
int hover(const std::vector<float>& obs, int) {
  const LunarHeuristicTargets t = lunar_heuristic_targets(obs);
  const double hover_todo = (0.5 - obs[1]) * 0.5 - obs[3] * 0.5;
  if (hover_todo > std::abs(t.angle_todo) && hover_todo > 0.05) return 2;
  if (t.angle_todo < -0.05) return 3;
  if (t.angle_todo > 0.05) return 1;
  return 0;
}

TEST(LunarEpisode, IsTruncatedOnThe1000thStepAndCannotContinue) {
  LunarLander env;
  std::vector<float> obs = env.reset(4);
  for (int t = 1; t <= 1000; ++t) {
    const StepResult r = env.step(hover(obs, t));
    obs = r.obs;
    ASSERT_FALSE(r.terminated) << t;
    ASSERT_EQ(r.truncated, t == 1000) << t;
    ASSERT_EQ(env.elapsed_steps(), t);
  }
  EXPECT_FALSE(env.running());
  EXPECT_THROW(env.step(0), std::logic_error);
  env.reset();
  EXPECT_NO_THROW(env.step(0));
}

TEST(LunarEpisode, StepAfterTerminationIsALogicError) {
  LunarLander env;
  run(env, env.reset(1), [](const auto&, int) { return 0; });
  EXPECT_THROW(env.step(0), std::logic_error);
  env.reset(1);
  EXPECT_NO_THROW(env.step(0));
}

TEST(LunarErrors, InvalidDiscreteActionsAreRejected) {
  LunarLander env;
  env.reset(0);
  EXPECT_THROW(env.step(-1), std::invalid_argument);
  EXPECT_THROW(env.step(4), std::invalid_argument);
  EXPECT_THROW(env.step(std::vector<double>{0.0, 0.0}), std::logic_error);
  EXPECT_EQ(env.elapsed_steps(), 0);  // nothing happened
  EXPECT_NO_THROW(env.step(3));
}

TEST(LunarErrors, InvalidContinuousActionsAreRejected) {
  LunarLander env({.continuous = true});
  env.reset(0);
  EXPECT_THROW(env.step(std::vector<double>{0.0}), std::invalid_argument);
  EXPECT_THROW(env.step(std::vector<double>{0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(env.step(std::vector<double>{std::nan(""), 0.0}), std::invalid_argument);
  EXPECT_THROW(env.step(std::vector<double>{0.0, INFINITY}), std::invalid_argument);
  EXPECT_THROW(env.step(0), std::logic_error);
  EXPECT_EQ(env.elapsed_steps(), 0);
  EXPECT_NO_THROW(env.step(std::vector<double>{0.5, -0.5}));
}

TEST(LunarErrors, StepBeforeResetAndSetStateAreLogicErrors) {
  LunarLander env;
  EXPECT_THROW(env.step(0), std::logic_error);
  EXPECT_THROW(env.state(), std::logic_error);
  EXPECT_THROW(env.observation64(), std::logic_error);
  EXPECT_THROW(env.info(), std::logic_error);
  env.reset(0);
  EXPECT_THROW(env.set_state({10, 13, 0, 0, 0, 0}), std::logic_error);
}

// A seeded random policy over `steps` steps (resetting as needed); every observation and reward.
std::vector<double> trace(Env& env, std::uint64_t seed, int steps, std::uint64_t policy_seed) {
  std::mt19937_64 policy(policy_seed);
  std::vector<double> out;
  std::vector<float> obs = env.reset(seed);
  out.insert(out.end(), obs.begin(), obs.end());
  for (int t = 0; t < steps; ++t) {
    StepResult r;
    if (env.num_actions() > 0) {
      r = env.step(static_cast<int>(policy() % 4));
    } else {
      const double a0 = static_cast<double>(policy() >> 11) * 0x1.0p-53 * 2 - 1;
      const double a1 = static_cast<double>(policy() >> 11) * 0x1.0p-53 * 2 - 1;
      r = env.step(std::vector<double>{a0, a1});
    }
    out.insert(out.end(), r.obs.begin(), r.obs.end());
    out.push_back(r.reward);
    if (r.terminated || r.truncated) {
      obs = env.reset();
      out.insert(out.end(), obs.begin(), obs.end());
    }
  }
  return out;
}

class LunarDeterminism : public ::testing::TestWithParam<const char*> {};

TEST_P(LunarDeterminism, SameSeedGivesTheSameEpisodesWhateverCameBefore) {
  const std::unique_ptr<Env> a = make(GetParam());
  const std::unique_ptr<Env> b = make(GetParam());
  const std::vector<double> first = trace(*a, 17, 300, 5);
  trace(*b, 99, 123, 6);  // a different history in b
  EXPECT_EQ(trace(*b, 17, 300, 5), first);
  EXPECT_EQ(trace(*a, 17, 300, 5), first);
  EXPECT_NE(trace(*a, 18, 300, 5), first);
}

TEST_P(LunarDeterminism, ResetWithoutSeedContinuesTheEngine) {
  const std::unique_ptr<Env> env = make(GetParam());
  const std::vector<float> first = env->reset(3);
  const std::vector<float> second = env->reset();
  EXPECT_NE(second, first);  // a new terrain and push, not a replay
  EXPECT_EQ(env->reset(3), first);
  EXPECT_EQ(env->reset(), second);
  // Never seeded, an environment starts from seed 0.
  EXPECT_EQ(make(GetParam())->reset(), make(GetParam())->reset(0));
}

INSTANTIATE_TEST_SUITE_P(BothVersions, LunarDeterminism,
                         ::testing::Values("LunarLander-v2", "LunarLanderContinuous-v2"));

TEST(LunarStepInto, FillsTheSameResultAsStep) {
  LunarLander a, b;
  a.reset(12);
  b.reset(12);
  StepResult out;
  for (int t = 0; t < 50; ++t) {
    const StepResult r = a.step(t % 4);
    b.step_into(t % 4, out);
    ASSERT_EQ(r.obs, out.obs);
    ASSERT_EQ(r.reward, out.reward);
    ASSERT_EQ(r.terminated, out.terminated);
    if (r.terminated) break;
  }
}

}  // namespace
}  // namespace fisherkit::envs
