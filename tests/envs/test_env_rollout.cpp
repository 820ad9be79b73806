// env_rollout, run as a process from ${FISHERKIT_BIN_DIR}: it reproduces the golden CSVs byte for
// byte and rejects bad arguments with exit status 2.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "fisherkit/test_support/run_tool.hpp"
#include "golden_trajectory.hpp"

namespace fisherkit::envs {
namespace {

using testing::GoldenCase;
using ::testing::HasSubstr;

using ProcessResult = fisherkit::test_support::ToolRun;

ProcessResult run_rollout(const std::vector<std::string>& args) {
  return fisherkit::test_support::run_tool("env_rollout", args);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') {
      out.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

/// The golden case's action column (rows 1..), comma-separated.
std::string action_list(const GoldenCase& c) {
  std::string list;
  for (const auto& row : testing::load_trajectory(c)) {
    if (row.step == 0) continue;
    list += (list.empty() ? "" : ",") + std::to_string(row.action);
  }
  return list;
}

std::string state_arg(const GoldenCase& c) {
  std::string s;
  for (const auto& v : c.init_text) s += (s.empty() ? "" : ",") + v;
  return s;
}

std::vector<GoldenCase> all_cases() {
  auto cases = testing::load_manifest("cartpole");
  auto acrobot = testing::load_manifest("acrobot");
  cases.insert(cases.end(), acrobot.begin(), acrobot.end());
  return cases;
}

class EnvRolloutGolden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(EnvRolloutGolden, ReproducesTheGoldenCsvByteForByte) {
  const GoldenCase& c = GetParam();
  const ProcessResult run =
      run_rollout({"--env", c.gym_id(), "--state", state_arg(c), "--actions", action_list(c)});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, testing::read_file_bytes(testing::golden_dir() + "/" + c.file));
}

TEST_P(EnvRolloutGolden, ReadsTheSameActionsFromAFile) {
  const GoldenCase& c = GetParam();
  std::string text = action_list(c);
  for (char& ch : text) ch = ch == ',' ? '\n' : ch;  // one action per line
  const fisherkit::test_support::ScratchFolder scratch("envs");
  const std::string path = (scratch / "actions.txt").string();
  std::ofstream(path) << text << "\n";
  const ProcessResult run =
      run_rollout({"--env", c.gym_id(), "--state", state_arg(c), "--actions-file", path});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, testing::read_file_bytes(testing::golden_dir() + "/" + c.file));
}

std::string case_name(const ::testing::TestParamInfo<GoldenCase>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Manifest, EnvRolloutGolden, ::testing::ValuesIn(all_cases()), case_name);

TEST(EnvRollout, CartPoleV0TruncatesAtStep200AndStops) {
  GoldenCase balance;
  for (const auto& c : testing::load_manifest("cartpole")) {
    if (c.steps >= 500) balance = c;
  }
  ASSERT_FALSE(balance.name.empty()) << "needs a 500-step CartPole case";
  const ProcessResult run = run_rollout(
      {"--env", "CartPole-v0", "--state", state_arg(balance), "--actions", action_list(balance)});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto got = lines(run.out);
  const auto ref = lines(testing::read_file_bytes(testing::golden_dir() + "/" + balance.file));
  ASSERT_EQ(got.size(), 1u + 201u);  // header, rows 0..200
  for (std::size_t i = 0; i < 201; ++i) EXPECT_EQ(got[i], ref[i]) << "line " << i;
  // Row 200 is the v1 row with truncated set: ...,reward,terminated,truncated,state...
  std::string expected = ref[201];
  const auto fields = testing::split_csv_line(expected);
  ASSERT_EQ(fields[0], "200");
  ASSERT_EQ(fields[8], "0");
  std::vector<std::string> changed = fields;
  changed[8] = "1";
  std::string joined;
  for (const auto& f : changed) joined += (joined.empty() ? "" : ",") + f;
  EXPECT_EQ(got[201], joined);
}

TEST(EnvRollout, SeededResetIsReproducibleAndSeedsDiffer) {
  const ProcessResult a =
      run_rollout({"--env", "CartPole-v1", "--seed", "7", "--actions", "1,0,1"});
  const ProcessResult b =
      run_rollout({"--env", "CartPole-v1", "--seed", "7", "--actions", "1,0,1"});
  const ProcessResult c =
      run_rollout({"--env", "CartPole-v1", "--seed", "8", "--actions", "1,0,1"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  EXPECT_EQ(lines(a.out).size(), 5u);
}

TEST(EnvRollout, RandomPolicyRunsTheRequestedStepsAndIsSeeded) {
  const ProcessResult a =
      run_rollout({"--env", "Acrobot-v1", "--seed", "3", "--policy", "random", "--steps", "40"});
  const ProcessResult b =
      run_rollout({"--env", "Acrobot-v1", "--seed", "3", "--policy", "random", "--steps", "40"});
  const ProcessResult c = run_rollout({"--env", "Acrobot-v1", "--seed", "3", "--policy", "random",
                                       "--steps", "40", "--policy-seed", "4"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(a.out, b.out);
  const auto la = lines(a.out), lc = lines(c.out);
  ASSERT_EQ(la.size(), 42u);  // header, row 0, 40 steps (Acrobot cannot swing up that fast)
  EXPECT_EQ(la[1], lc[1]) << "the same reset";
  EXPECT_NE(a.out, c.out) << "a different policy seed";
  std::vector<int> counts(3, 0);
  for (std::size_t i = 2; i < la.size(); ++i)
    ++counts.at(std::stoi(testing::split_csv_line(la[i])[1]));
  for (int n : counts) EXPECT_GT(n, 0) << "every action drawn";
}

TEST(EnvRollout, RandomPolicyWithAStateStopsAtTermination) {
  // Theta beyond the threshold after one step whatever the push.
  const ProcessResult run = run_rollout(
      {"--env", "CartPole-v1", "--state", "0,0,0.2094,3", "--policy", "random", "--steps", "10"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto l = lines(run.out);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(testing::split_csv_line(l[2])[7], "1") << l[2];
}

TEST(EnvRollout, HeuristicPolicyIsAnErrorForClassicControl) {
  for (const char* id : {"CartPole-v0", "CartPole-v1", "Acrobot-v1"}) {
    const ProcessResult run =
        run_rollout({"--env", id, "--seed", "1", "--policy", "heuristic", "--steps", "5"});
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_THAT(run.err, HasSubstr(std::string("no heuristic policy for ") + id));
    EXPECT_EQ(run.out, "");
  }
}

struct BadCall {
  std::string name;
  std::vector<std::string> args;
  std::string message;  // a piece of the expected stderr
};

void PrintTo(const BadCall& c, std::ostream* os) {
  *os << c.name;
}

class EnvRolloutBadArguments : public ::testing::TestWithParam<BadCall> {};

TEST_P(EnvRolloutBadArguments, ExitsWith2AndAMessageAndWritesNothing) {
  const ProcessResult run = run_rollout(GetParam().args);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr(GetParam().message));
  EXPECT_EQ(run.out, "");
}

const BadCall kBadCalls[] = {
    {"UnknownEnv", {"--env", "MountainCar-v0", "--seed", "1", "--actions", "0"}, "MountainCar-v0"},
    {"NoEnv", {"--seed", "1", "--actions", "0"}, "--env"},
    {"BadSeed", {"--env", "CartPole-v1", "--seed", "-3", "--actions", "0"}, "--seed"},
    {"SeedNotANumber", {"--env", "CartPole-v1", "--seed", "abc", "--actions", "0"}, "--seed"},
    {"StateAndSeed",
     {"--env", "CartPole-v1", "--seed", "1", "--state", "0,0,0,0", "--actions", "0"},
     "exactly one of --state and --seed"},
    {"NeitherStateNorSeed",
     {"--env", "CartPole-v1", "--actions", "0"},
     "exactly one of --state and --seed"},
    {"ShortState", {"--env", "CartPole-v1", "--state", "0,0,0", "--actions", "0"}, "4 components"},
    {"LongAcrobotState",
     {"--env", "Acrobot-v1", "--state", "0,0,0,0,0", "--actions", "0"},
     "4 components"},
    {"StateNotANumber", {"--env", "CartPole-v1", "--state", "0,0,x,0", "--actions", "0"}, "'x'"},
    {"StateNotFinite", {"--env", "CartPole-v1", "--state", "0,0,nan,0", "--actions", "0"}, "'nan'"},
    {"ActionOutOfRange",
     {"--env", "CartPole-v1", "--seed", "1", "--actions", "1,0,2"},
     "out of range"},
    {"AcrobotActionOutOfRange",
     {"--env", "Acrobot-v1", "--seed", "1", "--actions", "3"},
     "out of range"},
    {"NegativeAction", {"--env", "CartPole-v1", "--seed", "1", "--actions", "-1"}, "out of range"},
    {"ActionNotAnInteger",
     {"--env", "CartPole-v1", "--seed", "1", "--actions", "1.5"},
     "not an integer"},
    {"ActionsAndPolicy",
     {"--env", "CartPole-v1", "--seed", "1", "--actions", "0", "--policy", "random", "--steps",
      "3"},
     "exactly one of --actions, --actions-file and --policy"},
    {"NoActionSource",
     {"--env", "CartPole-v1", "--seed", "1"},
     "exactly one of --actions, --actions-file and --policy"},
    {"MissingActionsFile",
     {"--env", "CartPole-v1", "--seed", "1", "--actions-file", "/nonexistent/actions.txt"},
     "cannot read"},
    {"PolicyWithoutSteps",
     {"--env", "CartPole-v1", "--seed", "1", "--policy", "random"},
     "--steps"},
    {"StepsWithoutPolicy",
     {"--env", "CartPole-v1", "--seed", "1", "--actions", "0", "--steps", "3"},
     "--steps"},
    {"UnknownPolicy",
     {"--env", "CartPole-v1", "--seed", "1", "--policy", "greedy", "--steps", "3"},
     "greedy"},
    {"NegativeSteps",
     {"--env", "CartPole-v1", "--seed", "1", "--policy", "random", "--steps", "-1"},
     "--steps"},
    {"UnknownOption",
     {"--env", "CartPole-v1", "--seed", "1", "--actions", "0", "--speed", "2"},
     "--speed"},
};

std::string bad_name(const ::testing::TestParamInfo<BadCall>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Cli, EnvRolloutBadArguments, ::testing::ValuesIn(kBadCalls), bad_name);

}  // namespace
}  // namespace fisherkit::envs
