// Every golden trajectory in $FISHERKIT_SHARED_DIR/golden/envs (listed by manifest.csv, so new
// files are picked up) reproduces: one step at a time from each recorded state, and open loop
// from the initial state.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "fisherkit/envs/env.hpp"
#include "golden_trajectory.hpp"

namespace fisherkit::envs {
namespace {

using testing::close_relative;
using testing::GoldenCase;
using testing::GoldenRow;

std::vector<GoldenCase> all_cases() {
  auto cases = testing::load_manifest("cartpole");
  auto acrobot = testing::load_manifest("acrobot");
  cases.insert(cases.end(), acrobot.begin(), acrobot.end());
  return cases;
}

TEST(GoldenManifest, ListsCasesForBothClassicEnvironments) {
  EXPECT_GE(testing::load_manifest("cartpole").size(), 1u) << testing::golden_dir();
  EXPECT_GE(testing::load_manifest("acrobot").size(), 1u) << testing::golden_dir();
}

class GoldenTrajectory : public ::testing::TestWithParam<GoldenCase> {
 protected:
  void SetUp() override {
    rows_ = testing::load_trajectory(GetParam());
    env_ = make(GetParam().gym_id());
  }
  std::vector<GoldenRow> rows_;
  std::unique_ptr<Env> env_;
};

TEST_P(GoldenTrajectory, FileAgreesWithManifest) {
  const GoldenCase& c = GetParam();
  ASSERT_EQ(static_cast<int>(rows_.size()), c.steps + 1);
  EXPECT_EQ(rows_.back().terminated, c.terminated);
  EXPECT_EQ(rows_[0].state, c.init);
  EXPECT_EQ(static_cast<int>(rows_[0].obs.size()), env_->observation_size());
}

TEST_P(GoldenTrajectory, EveryOneStepTransitionMatchesTo1e12) {
  for (std::size_t t = 1; t < rows_.size(); ++t) {
    const GoldenRow& before = rows_[t - 1];
    const GoldenRow& ref = rows_[t];
    env_->set_state(before.state);
    const StepResult r = env_->step(ref.action);
    SCOPED_TRACE("step " + std::to_string(t));
    const std::vector<double> state = env_->state();
    const std::vector<double> obs = env_->observation64();
    ASSERT_EQ(state.size(), ref.state.size());
    ASSERT_EQ(obs.size(), ref.obs.size());
    for (std::size_t i = 0; i < state.size(); ++i) {
      EXPECT_TRUE(close_relative(state[i], ref.state[i], 1e-12))
          << "state_" << i << ": " << state[i] << " vs " << ref.state[i];
    }
    for (std::size_t i = 0; i < obs.size(); ++i) {
      EXPECT_TRUE(close_relative(obs[i], ref.obs[i], 1e-12))
          << "obs_" << i << ": " << obs[i] << " vs " << ref.obs[i];
    }
    EXPECT_EQ(r.reward, ref.reward);
    EXPECT_EQ(r.terminated, ref.terminated);
  }
}

TEST_P(GoldenTrajectory, Float32ObservationsMatchExactly) {
  for (std::size_t t = 1; t < rows_.size(); ++t) {
    env_->set_state(rows_[t - 1].state);
    const StepResult r = env_->step(rows_[t].action);
    ASSERT_EQ(r.obs, rows_[t].obs32) << "step " << t;
    std::vector<float> cast;
    for (double v : rows_[t].obs) cast.push_back(static_cast<float>(v));
    ASSERT_EQ(cast, rows_[t].obs32) << "the file's own obs32 = (float)obs, step " << t;
  }
}

TEST_P(GoldenTrajectory, OpenLoopRolloutMatchesTo1e9UpToItsHorizon) {
  const GoldenCase& c = GetParam();
  env_->set_state(rows_[0].state);
  std::vector<std::vector<double>> states{env_->state()};
  std::vector<StepResult> results(1);
  for (std::size_t t = 1; t < rows_.size(); ++t) {
    results.push_back(env_->step(rows_[t].action));
    states.push_back(env_->state());
    if (results.back().terminated || results.back().truncated) break;
  }
  const std::size_t horizon = std::min<std::size_t>(c.open_loop_horizon, states.size() - 1);
  for (std::size_t t = 1; t <= horizon; ++t) {
    SCOPED_TRACE("step " + std::to_string(t));
    for (std::size_t i = 0; i < states[t].size(); ++i) {
      EXPECT_NEAR(states[t][i], rows_[t].state[i], 1e-9) << "state_" << i;
    }
    EXPECT_EQ(results[t].reward, rows_[t].reward);
    EXPECT_EQ(results[t].terminated, rows_[t].terminated);
    EXPECT_EQ(results[t].truncated, rows_[t].truncated);
  }
  if (c.end_robust) {
    EXPECT_EQ(states.size(), rows_.size()) << "episode length";
    EXPECT_EQ(results.back().terminated, c.terminated);
  }
}

std::string case_name(const ::testing::TestParamInfo<GoldenCase>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Manifest, GoldenTrajectory, ::testing::ValuesIn(all_cases()), case_name);

}  // namespace
}  // namespace fisherkit::envs
