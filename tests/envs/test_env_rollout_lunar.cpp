// env_rollout on LunarLander, run as a process from ${FISHERKIT_BIN_DIR}: the heuristic policy for
// both action kinds, the lander-body state columns, and --state refused with exit status 2.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fisherkit/envs/lunar_lander.hpp"
#include "fisherkit/envs/lunar_lander_heuristic.hpp"
#include "fisherkit/test_support/run_tool.hpp"
#include "golden_trajectory.hpp"

namespace fisherkit::envs {
namespace {

using ::testing::HasSubstr;

using ProcessResult = fisherkit::test_support::ToolRun;

ProcessResult run_rollout(const std::string& args) {
  return fisherkit::test_support::run_tool("env_rollout", fisherkit::test_support::words(args));
}

std::vector<std::vector<std::string>> rows(const std::string& text) {
  std::vector<std::vector<std::string>> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') {
      out.push_back(testing::split_csv_line(text.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

TEST(EnvRolloutLunar, HeaderHasEightObservationsAndSixLanderStateColumns) {
  const ProcessResult run =
      run_rollout("--env LunarLander-v2 --seed 3 --policy heuristic --steps 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto r = rows(run.out);
  ASSERT_EQ(r.size(), 4u);  // header, the reset row and two steps
  std::vector<std::string> expected{"step", "action"};
  for (int i = 0; i < 8; ++i) expected.push_back("obs_" + std::to_string(i));
  for (const char* c : {"reward", "terminated", "truncated"}) expected.push_back(c);
  for (int i = 0; i < 6; ++i) expected.push_back("state_" + std::to_string(i));
  for (int i = 0; i < 8; ++i) expected.push_back("obs32_" + std::to_string(i));
  EXPECT_EQ(r[0], expected);
  EXPECT_EQ(r[1][0], "0");
  EXPECT_EQ(r[1][1], "-1");
}

// The rollout agrees with driving the library directly: same actions, states and rewards.
void expect_matches_library(bool continuous) {
  const std::string id = continuous ? "LunarLanderContinuous-v2" : "LunarLander-v2";
  const ProcessResult run =
      run_rollout("--env " + id + " --seed 5 --policy heuristic --steps 1000");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto r = rows(run.out);

  LunarLander env({.continuous = continuous});
  std::vector<float> obs = env.reset(5);
  double total = 0, csv_total = 0;
  std::size_t row = 2;
  for (;; ++row) {
    ASSERT_LT(row, r.size());
    const std::vector<double> s = env.state();
    for (int i = 0; i < 6; ++i) ASSERT_EQ(std::strtod(r[row - 1][13 + i].c_str(), nullptr), s[i]);
    StepResult step;
    if (continuous) {
      const std::vector<double> a = lunar_heuristic_continuous(obs);
      char text[80];
      std::snprintf(text, sizeof text, "%.17g:%.17g", a[0], a[1]);
      ASSERT_EQ(r[row][1], text) << row;
      step = env.step(a);
    } else {
      const int a = lunar_heuristic_discrete(obs);
      ASSERT_EQ(r[row][1], std::to_string(a)) << row;
      step = env.step(a);
    }
    obs = step.obs;
    total += step.reward;
    csv_total += std::strtod(r[row][10].c_str(), nullptr);
    if (step.terminated || step.truncated) break;
  }
  EXPECT_EQ(row + 1, r.size());  // the rollout stops where the episode ends
  EXPECT_EQ(r.back()[11] == "1" || r.back()[12] == "1", true);
  EXPECT_EQ(csv_total, total);
  EXPECT_GT(total, 100.0);  // the heuristic lands this one
}

TEST(EnvRolloutLunar, DiscreteHeuristicRolloutMatchesTheLibrary) {
  expect_matches_library(false);
}

TEST(EnvRolloutLunar, ContinuousHeuristicRolloutMatchesTheLibrary) {
  expect_matches_library(true);
}

TEST(EnvRolloutLunar, StateIsRefusedWithExitStatus2) {
  const ProcessResult run =
      run_rollout("--env LunarLander-v2 --state 10,13,0,0,0,0 --policy heuristic --steps 5");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--state"));
  EXPECT_THAT(run.err, HasSubstr("not supported"));
  EXPECT_EQ(run.out, "");
}

TEST(EnvRolloutLunar, ContinuousActionsAreReadFromTheList) {
  const ProcessResult run =
      run_rollout("--env LunarLanderContinuous-v2 --seed 1 --actions 0.5:-0.75,1:0");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto r = rows(run.out);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[2][1], "0.5:-0.75");
  EXPECT_EQ(r[3][1], "1:0");
}

}  // namespace
}  // namespace fisherkit::envs
