// The ngdqn command: bad input is refused before anything runs (exit 2), a non-finite step stops
// the run (exit 1) leaving readable files, and a run SIGKILLed mid-way and resumed gives the same
// deterministic columns (and the same Fisher log) as an uninterrupted run.

#include "fisherkit/fisher/fisher_log.hpp"
#include "fisherkit/test_support/run_tool.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;

ToolRun run(const std::vector<std::string>& args) {
  return fisherkit::test_support::run_tool("ngdqn", args);
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

// The deterministic columns of an episodes.csv row: all but solve_seconds and wall_seconds.
std::string deterministic(const std::string& row) {
  std::vector<std::string> f;
  std::stringstream ss(row);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  EXPECT_EQ(f.size(), 9u) << row;
  std::string out;
  for (std::size_t i = 0; i < 7 && i < f.size(); ++i) out += f[i] + ",";
  return out;
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

struct BadInputCase {
  const char* name;
  std::vector<std::string> args;
  const char* message;
};

class BadInput : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(BadInput, IsRefusedWithExitTwoBeforeAnythingIsWritten) {
  const ScratchFolder scratch("agent_cli");
  const fs::path dir = scratch / "out";
  const auto o = run(with(GetParam().args, {"--out", dir.string()}));
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_THAT(o.err, HasSubstr(GetParam().message));
  EXPECT_FALSE(fs::exists(dir)) << "nothing may be written on bad input";
}

INSTANTIATE_TEST_SUITE_P(
    Ngdqn, BadInput,
    ::testing::Values(
        BadInputCase{
            "preset", {"train", "--preset", "ngdqn-adam", "--env", "CartPole-v0"}, "ngdqn-adam"},
        BadInputCase{"env", {"train", "--preset", "dqn", "--env", "Pong-v0"}, "Pong-v0"},
        BadInputCase{"continuous",
                     {"train", "--preset", "ngdqn-cg", "--env", "LunarLanderContinuous-v2"},
                     "LunarLanderContinuous-v2"},
        BadInputCase{
            "field", {"train", "--preset", "dqn", "--env", "CartPole-v0", "--set", "lr=1"}, "lr"},
        BadInputCase{
            "solver",
            {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--set", "solver=qr"},
            "qr"},
        BadInputCase{
            "init",
            {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--set", "init=xavier"},
            "known: glorot, normal"},
        BadInputCase{"range",
                     {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--set", "gamma=2"},
                     "gamma"},
        BadInputCase{"episodes",
                     {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--episodes", "0"},
                     "episodes"},
        BadInputCase{"episodes_fraction",
                     {"train", "--preset", "dqn", "--env", "CartPole-v0", "--episodes", "1.5"},
                     "--episodes: must be an integer >= 1, not '1.5'"},
        // CLI11 alone would read -1 into the unsigned seed as 2^64 - 1 and train that run.
        BadInputCase{"seed_negative",
                     {"train", "--preset", "dqn", "--env", "CartPole-v0", "--seed", "-1"},
                     "--seed: must be an integer in [0, 2^64), not '-1'"},
        BadInputCase{"log_every",
                     {"train", "--preset", "dqn", "--env", "CartPole-v0", "--log-every", "abc"},
                     "--log-every: must be an integer >= 1, not 'abc'"},
        BadInputCase{
            "checkpoint_every",
            {"train", "--preset", "dqn", "--env", "CartPole-v0", "--checkpoint-every", "-1"},
            "--checkpoint-every: must be an integer >= 0, not '-1'"},
        BadInputCase{
            "flag", {"train", "--preset", "dqn", "--env", "CartPole-v0", "--colour"}, "colour"},
        BadInputCase{"budget_unit",
                     {"train", "--preset", "dqn", "--env", "CartPole-v0", "--time-budget", "6d"},
                     "--time-budget 6d: expected a duration >= 0 such as 21600, 90s, 360m or 6h"},
        BadInputCase{"budget_negative",
                     {"train", "--preset", "dqn", "--env", "CartPole-v0", "--time-budget=-1h"},
                     "--time-budget -1h"},
        BadInputCase{"budget_nan",
                     {"train", "--preset", "dqn", "--env", "CartPole-v0", "--time-budget", "nan"},
                     "--time-budget nan"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Ngdqn, ANonFiniteStepStopsWithExitOneAndKeepsTheFiles) {
  const ScratchFolder scratch("agent_cli");
  const fs::path dir = scratch / "nan";
  const auto o2 = run({"train", "--preset", "ngdqn-minresqlp", "--env", "CartPole-v0", "--out",
                       dir.string(), "--episodes", "20", "--set", "learning_rate=1e308", "--set",
                       "batch_size=16", "--progress", "none"});
  EXPECT_EQ(o2.exit_code, 1) << o2.err;
  EXPECT_THAT(o2.err, HasSubstr("non-finite"));
  EXPECT_THAT(o2.err, HasSubstr("update "));
  EXPECT_THAT(o2.err, HasSubstr("episode "));
  ASSERT_TRUE(fs::exists(dir / "episodes.csv"));
  EXPECT_EQ(lines(dir / "episodes.csv").front().substr(0, 14), "episode,steps,");
  std::ifstream s(dir / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  EXPECT_EQ(summary["status"], "fault");
  EXPECT_THAT(summary["message"].get<std::string>(), HasSubstr("non-finite"));
  EXPECT_TRUE(fs::exists(dir / "config.json"));
}

TEST(Ngdqn, WritesConfigEpisodesAndSummary) {
  const ScratchFolder scratch("agent_cli");
  const fs::path dir = scratch / "files";
  const auto o =
      run({"train", "--preset", "dqn-target", "--env", "CartPole-v0", "--episodes", "12", "--seed",
           "9", "--out", dir.string(), "--set", "learning_starts=100", "--progress", "plain"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("dqn-target CartPole-v0"));  // the plain progress line
  std::ifstream c(dir / "config.json");
  const auto config = nlohmann::json::parse(c);
  EXPECT_EQ(config["preset"], "dqn-target");
  EXPECT_EQ(config["env"], "CartPole-v0");
  EXPECT_EQ(config["seed"], 9);
  EXPECT_EQ(config["learning_starts"], 100);
  const auto rows = lines(dir / "episodes.csv");
  ASSERT_EQ(rows.size(), 13u);
  EXPECT_EQ(rows[0],
            "episode,steps,return,epsilon,learning_rate,damping,solver_iterations,solve_seconds,"
            "wall_seconds");
  std::ifstream s(dir / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  EXPECT_EQ(summary["episodes"], 12);
  EXPECT_TRUE(summary["best_100_episode_average"].is_null());  // fewer than 100 episodes
  EXPECT_GT(summary["total_steps"].get<int>(), 12);
  EXPECT_GT(summary["wall_seconds"].get<double>(), 0.0);
  std::ifstream rj(dir / "run.json");
  const auto run_json = nlohmann::json::parse(rj);
  ASSERT_TRUE(run_json.contains("build")) << run_json.dump();
  EXPECT_TRUE(run_json["build"]["native"].is_boolean());
  EXPECT_THAT(run_json["build"]["isa"].get<std::string>(), ::testing::Not(::testing::IsEmpty()));
  EXPECT_TRUE(run_json["build"]["features"].is_string());
  EXPECT_THAT(run_json["build"]["tanh"].get<std::string>(), HasSubstr("Sleef_tanh"));
  // A second train into the same folder is refused unless forced.
  const auto again =
      run({"train", "--preset", "dqn", "--env", "CartPole-v0", "--out", dir.string()});
  EXPECT_EQ(again.exit_code, 2);
}

TEST(Ngdqn, AKilledRunResumesToTheSameEpisodesAndFisherLog) {
  const std::vector<std::string> common = {"train",      "--preset",    "ngdqn-minresqlp",
                                           "--env",      "CartPole-v0", "--episodes",
                                           "60",         "--seed",      "5",
                                           "--progress", "none",        "--log-every",
                                           "25",         "--set",       "hidden_layers=32"};
  const ScratchFolder scratch("agent_cli");
  const fs::path whole = scratch / "whole", killed = scratch / "killed";
  const auto a =
      run(with(common, {"--out", whole.string(), "--log-fisher", (whole.string() + ".h5")}));
  ASSERT_EQ(a.exit_code, 0) << a.err;

  const pid_t pid = fisherkit::test_support::spawn_program(
      fisherkit::test_support::tool_path("ngdqn"),
      with(common, {"--out", killed.string(), "--checkpoint-every", "4", "--log-fisher",
                    killed.string() + ".h5"}),
      "", (scratch / "killed_stderr.txt").string());
  // Kill once 14 episodes are written: between checkpoints (after episode 12, before 16).
  bool exited_early = false;
  for (;;) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      exited_early = true;
      break;
    }
    if (fs::exists(killed / "episodes.csv") && lines(killed / "episodes.csv").size() >= 15) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(exited_early) << "the child finished before it could be killed";
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st));
  ASSERT_TRUE(fs::exists(killed / "checkpoint.bin"));

  const auto r = run({"train", "--resume", killed.string(), "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const auto wa = lines(whole / "episodes.csv"), wb = lines(killed / "episodes.csv");
  ASSERT_EQ(wa.size(), 61u);
  ASSERT_EQ(wb.size(), wa.size());
  for (std::size_t i = 1; i < wa.size(); ++i)
    EXPECT_EQ(deterministic(wa[i]), deterministic(wb[i])) << "row " << i;

  fisherkit::fisher::FisherLogReader la(whole.string() + ".h5"), lb(killed.string() + ".h5");
  ASSERT_GT(la.count(), 2);
  ASSERT_EQ(la.count(), lb.count());
  for (std::int64_t i = 0; i < la.count(); ++i) {
    const auto sa = la.read(i), sb = lb.read(i);
    EXPECT_EQ(sa.update, sb.update);
    EXPECT_EQ(sa.update % 25, 0);
    EXPECT_EQ(sa.theta, sb.theta) << "snapshot " << i;
    ASSERT_TRUE(sa.solve.has_value());
    EXPECT_EQ(sa.solve->x, sb.solve->x) << "snapshot " << i;
    EXPECT_EQ(sa.solve->solver, "minres-qlp");
  }
}

// --time-budget stops a run at the first episode end past the budget, with the state saved and a
// summary that says so; the budget counts the run's training time across resumes, so resuming
// with the same one adds nothing and resuming with a larger one continues from where it stopped.
// 100,000 CartPole episodes, eight steps and an update each at the least, cannot fit in the
// budgets on any machine.
TEST(Ngdqn, ATimeBudgetStopsTheRunResumablyAndALargerOneExtendsIt) {
  const ScratchFolder scratch("agent_cli");
  const fs::path dir = scratch / "budget";
  const auto summary = [&] {
    std::ifstream s(dir / "summary.json");
    return nlohmann::json::parse(s);
  };
  const auto first =
      run({"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--episodes", "100000",
           "--seed", "2", "--set", "hidden_layers=256", "--progress", "none", "--checkpoint-every",
           "1000", "--time-budget", "0.3s", "--out", dir.string()});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.err, HasSubstr("stopped at the time budget of 0.3 s after"));
  auto s = summary();
  EXPECT_EQ(s["status"], "time_budget");
  const auto stopped_at = s["episodes"].get<std::int64_t>();
  EXPECT_GE(stopped_at, 1);
  EXPECT_LT(stopped_at, 100000);
  EXPECT_GE(s["wall_seconds"].get<double>(), 0.3);
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr(" of 100000 episodes"));
  EXPECT_EQ(lines(dir / "episodes.csv").size(), static_cast<std::size_t>(stopped_at) + 1);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.bin")) << "the stop saves the state";
  std::ifstream rj(dir / "run.json");
  EXPECT_EQ(nlohmann::json::parse(rj)["time_budget_seconds"], 0.3);

  const auto same = run({"train", "--resume", dir.string(), "--progress", "none"});
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(summary()["episodes"], stopped_at) << "the recorded budget is already spent";

  const auto longer =
      run({"train", "--resume", dir.string(), "--progress", "none", "--time-budget", "0.9"});
  ASSERT_EQ(longer.exit_code, 0) << longer.err;
  s = summary();
  EXPECT_GT(s["episodes"].get<std::int64_t>(), stopped_at);
  EXPECT_GE(s["wall_seconds"].get<double>(), 0.9);
  std::ifstream rj2(dir / "run.json");
  const auto recorded = nlohmann::json::parse(rj2);
  EXPECT_EQ(recorded["time_budget_seconds"], 0.9);
  EXPECT_TRUE(recorded.contains("build")) << "the build that started the run is kept";
}

// run.json's "build" names the build that trained. --resume reads it: a folder from before the
// key (none) resumes silently, another build's resumes with a warning (its numbers will differ),
// and a misspelt key is still refused.
TEST(Ngdqn, AResumeChecksTheBuildThatWroteTheRunFolder) {
  const ScratchFolder scratch("agent_cli");
  const fs::path dir = scratch / "run";
  const auto first = run({"train", "--preset", "dqn", "--env", "CartPole-v0", "--episodes", "2",
                          "--seed", "1", "--progress", "none", "--out", dir.string()});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::ifstream in(dir / "run.json");
  const nlohmann::json recorded = nlohmann::json::parse(in);
  in.close();
  const auto resume_with = [&](const nlohmann::json& j) {
    std::ofstream(dir / "run.json") << j.dump(2) << '\n';
    return run({"train", "--resume", dir.string(), "--progress", "none"});
  };

  const auto same = resume_with(recorded);
  EXPECT_EQ(same.exit_code, 0) << same.err;
  EXPECT_THAT(same.err, ::testing::Not(HasSubstr("another build")));

  nlohmann::json before_the_key = recorded;
  before_the_key.erase("build");
  const auto old = resume_with(before_the_key);
  EXPECT_EQ(old.exit_code, 0) << old.err;
  EXPECT_THAT(old.err, ::testing::Not(HasSubstr("another build")));

  nlohmann::json other = recorded;
  other["build"]["isa"] = "x86-64-v1";
  other["build"]["native"] = !recorded["build"]["native"].get<bool>();
  const auto warned = resume_with(other);
  EXPECT_EQ(warned.exit_code, 0) << warned.err;
  EXPECT_THAT(warned.err, HasSubstr("written by another build"));

  nlohmann::json misspelt = recorded;
  misspelt["bulid"] = misspelt["build"];
  const auto refused = resume_with(misspelt);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("unknown key 'bulid'"));
}
