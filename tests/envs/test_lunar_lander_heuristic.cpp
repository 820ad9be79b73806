// Gym's heuristic controller: its decision rule on hand-made observations, and its behaviour as a
// smoke test of the whole environment (it lands most episodes, with high returns).

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fisherkit/envs/lunar_lander.hpp"
#include "fisherkit/envs/lunar_lander_heuristic.hpp"

namespace fisherkit::envs {
namespace {

using Obs = std::vector<float>;

TEST(LunarHeuristic, FiresTheMainEngineWhenBelowTheHoverTarget) {
  const Obs below{0, -0.5f, 0, 0, 0, 0, 0, 0};  // hover_todo = 0.25, angle_todo = 0
  EXPECT_EQ(lunar_heuristic_discrete(below), 2);
  EXPECT_EQ(lunar_heuristic_continuous(below), (std::vector<double>{1.0, 0.0}));  // 20·0.25-1 = 4
  const Obs falling{0, 0.1f, 0, -0.3f, 0, 0, 0, 0};  // hover_todo = -0.05 + 0.15 = 0.1
  EXPECT_EQ(lunar_heuristic_discrete(falling), 2);
  EXPECT_NEAR(lunar_heuristic_continuous(falling)[0], 20 * 0.1 - 1, 1e-6);
}

TEST(LunarHeuristic, CorrectsTheAngleWithTheSideEngines) {
  // Tilted counter-clockwise (s4 > 0): angle_todo = -0.15, fire the right engine (3).
  const Obs ccw{0, 0.5f, 0, 0, 0.3f, 0, 0, 0};
  EXPECT_EQ(lunar_heuristic_discrete(ccw), 3);
  EXPECT_DOUBLE_EQ(lunar_heuristic_continuous(ccw)[1], 1.0);  // -20·(-0.15) = 3, clipped
  const Obs cw{0, 0.5f, 0, 0, -0.3f, 0, 0, 0};
  EXPECT_EQ(lunar_heuristic_discrete(cw), 1);
  EXPECT_DOUBLE_EQ(lunar_heuristic_continuous(cw)[1], -1.0);
  // Small errors (|angle_todo| <= 0.05) and no hover demand: do nothing.
  const Obs calm{0, 0.5f, 0, 0, 0.05f, 0, 0, 0};
  EXPECT_EQ(lunar_heuristic_discrete(calm), 0);
  EXPECT_NEAR(lunar_heuristic_continuous(calm)[1], 0.5,
              1e-6);  // inside the side engines' dead zone
  EXPECT_DOUBLE_EQ(lunar_heuristic_continuous(calm)[0], -1.0);
}

TEST(LunarHeuristic, LeansTowardsThePadButAtMost04Rad) {
  // Far right and drifting right: the target angle is clipped to +0.4 (lean to push left).
  const LunarHeuristicTargets t = lunar_heuristic_targets(Obs{0.8f, 1, 0.5f, 0, 0, 0, 0, 0});
  EXPECT_NEAR(t.angle_todo, 0.4 * 0.5, 1e-7);
  EXPECT_NEAR(t.hover_todo, (0.55 * 0.8 - 1) * 0.5, 1e-7);
  const LunarHeuristicTargets u =
      lunar_heuristic_targets(Obs{-0.2f, 1, 0.05f, 0, 0.1f, 0.2f, 0, 0});
  EXPECT_NEAR(u.angle_todo, ((-0.2 * 0.5 + 0.05) - 0.1) * 0.5 - 0.2, 1e-7);
}

TEST(LunarHeuristic, AfterTouchdownItOnlyBrakesTheDescent) {
  const Obs touching{0.3f, 0, 0.4f, -0.2f, 0.2f, 0.5f, 1, 0};
  const LunarHeuristicTargets t = lunar_heuristic_targets(touching);
  EXPECT_DOUBLE_EQ(t.angle_todo, 0.0);
  EXPECT_NEAR(t.hover_todo, 0.1, 1e-7);
  EXPECT_EQ(lunar_heuristic_discrete(touching), 2);
  EXPECT_EQ(lunar_heuristic_discrete(Obs{0.3f, 0, 0.4f, -0.05f, 0.2f, 0.5f, 0, 1}), 0);
}

TEST(LunarHeuristic, RejectsObservationsOfTheWrongSize) {
  EXPECT_THROW(lunar_heuristic_discrete(Obs(7, 0.0f)), std::invalid_argument);
  EXPECT_THROW(lunar_heuristic_continuous(Obs(9, 0.0f)), std::invalid_argument);
}

struct EpisodeSummary {
  double mean_return = 0;
  int landed = 0;  // ended at rest (+100)
};

EpisodeSummary heuristic_episodes(bool continuous, std::uint64_t first_seed, int episodes) {
  LunarLander env({.continuous = continuous});
  EpisodeSummary s;
  for (int e = 0; e < episodes; ++e) {
    std::vector<float> obs = env.reset(first_seed + e);
    double total = 0;
    StepResult r;
    do {
      r = continuous ? env.step(lunar_heuristic_continuous(obs))
                     : env.step(lunar_heuristic_discrete(obs));
      total += r.reward;
      obs = r.obs;
    } while (!r.terminated && !r.truncated);
    s.mean_return += total / episodes;
    s.landed += r.terminated && r.reward == 100.0;
  }
  return s;
}

// Bounds: over seeds 0..499 the continuous heuristic averages 281 (Gym: about 283) and its mean
// over any 20 consecutive seeds stays within 249..310; the discrete one averages 227 (about one
// episode in ten ends at -100, half on the hull, half off the screen: the main engine has
// priority, so it sometimes thrusts while tilted) with 20-seed means from 122 upwards. Seeds
// 0..19 give 281 and
// 254. The bounds sit well below every 20-seed window, yet far above what a wrong sign, a missing
// engine or a broken reward would give (the no-op policy averages -153 over seeds 0..99).
TEST(LunarHeuristic, ContinuousLandsAlmostEveryEpisodeWithAMeanAbove240) {
  const EpisodeSummary s = heuristic_episodes(true, 0, 20);
  EXPECT_GT(s.mean_return, 240.0);
  EXPECT_GE(s.landed, 18);
}

TEST(LunarHeuristic, DiscreteLandsMostEpisodesWithAMeanAbove100) {
  const EpisodeSummary s = heuristic_episodes(false, 0, 20);
  EXPECT_GT(s.mean_return, 100.0);
  EXPECT_GE(s.landed, 14);
}

}  // namespace
}  // namespace fisherkit::envs
