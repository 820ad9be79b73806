// The sweep command on this machine, with real `ngdqn train` runs of a few episodes: plan, run N
// at a time, skip what is done, resume after its own kill, refuse bad specs before writing
// anything, and report the state of every run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include "sweep_test_support.hpp"

using namespace fisherkit::sweep_test;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::spawn_program;
using fisherkit::test_support::tool_path;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

// 2 presets x 2 seeds x 3 episodes: about half a second per run.
json tiny_spec() {
  return {{"name", "tiny"},  {"envs", {"CartPole-v0"}}, {"presets", {"ngdqn-cg", "dqn-target"}},
          {"seeds", {1, 2}}, {"episodes", 3},           {"set", {{"batch_size", 16}}}};
}

// One run long enough to be killed on the way (an untrained agent: ~10 steps an episode).
json long_spec(int episodes) {
  return {{"name", "long"},          {"envs", {"CartPole-v0"}},
          {"presets", {"ngdqn-cg"}}, {"seeds", {1}},
          {"episodes", episodes},    {"set", {{"batch_size", 16}, {"learning_rate", 1e-6}}},
          {"checkpoint_every", 5}};
}

json status_of(const fs::path& dir) {
  const auto r = sweep({"status", dir.string(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return json::parse(r.out);
}

}  // namespace

TEST(SweepLocal, PlanListsEveryRunAndItsFolder) {
  ScratchFolder dir;
  const auto spec = write_spec(dir / "tiny.json", tiny_spec());
  auto r = sweep({"plan", spec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr("sweep tiny: 4 runs, folders under DIR/runs/"),
                           HasSubstr("CartPole-v0__ngdqn-cg__batch_size=16__seed-1"),
                           HasSubstr("CartPole-v0__dqn-target__batch_size=16__seed-2")));
  r = sweep({"plan", spec.string(), "--json", "--out", (dir / "sw").string(), "--match", "dqn-t"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["folder"],
            (dir / "sw" / "runs" / "CartPole-v0__dqn-target__batch_size=16__seed-1").string());
  EXPECT_EQ(j["runs"][0]["status"], "pending");
  EXPECT_EQ(j["runs"][0]["overrides"], json({{"batch_size", "16"}}));
  EXPECT_FALSE(fs::exists(dir / "sw")) << "plan writes nothing";
}

TEST(SweepLocal, BadSpecsExit2NamingTheProblemAndWriteNothing) {
  ScratchFolder dir;
  const auto out = dir / "sw";
  const std::vector<std::pair<json, std::string>> cases = {
      {[] {
         auto j = tiny_spec();
         j["grdi"] = json::object();
         return j;
       }(),
       "unknown key 'grdi'"},
      {[] {
         auto j = tiny_spec();
         j["grid"] = {{"lerning_rate", {0.1}}};
         return j;
       }(),
       "grid.lerning_rate: unknown ngdqn config field 'lerning_rate'"},
      {[] {
         auto j = tiny_spec();
         j["grid"] = {{"learning_rate", {0.1, -1}}};
         return j;
       }(),
       "grid.learning_rate = -1: invalid configuration: learning_rate must be finite and > 0 (4 "
       "runs, e.g. CartPole-v0__ngdqn-cg__batch_size=16__learning_rate=-1__seed-1)"},
      {[] {
         auto j = tiny_spec();
         j["set"] = {{"batch_size", "big"}};
         return j;
       }(),
       "set.batch_size = \"big\": expected an integer"},
      {[] {
         auto j = tiny_spec();
         j["presets"] = {"ngdqn-sgd"};
         return j;
       }(),
       "presets[0]: unknown preset 'ngdqn-sgd'"},
      {[] {
         auto j = tiny_spec();
         j["episodes"] = {{"Acrobot-v1", 5}};
         return j;
       }(),
       "'Acrobot-v1' is not one of the spec's envs"},
  };
  for (const auto& [spec, message] : cases) {
    const auto file = write_spec(dir / "bad.json", spec);
    for (const char* command : {"run", "submit", "plan"}) {
      const auto r = sweep({command, file.string(), "--out", out.string()});
      EXPECT_EQ(r.exit_code, 2) << command << " " << spec.dump();
      EXPECT_THAT(r.err, HasSubstr(message)) << command;
      EXPECT_THAT(r.err, HasSubstr(file.string()));
      EXPECT_FALSE(fs::exists(out)) << command << " wrote " << out;
    }
  }
  write_file(dir / "broken.json", "{\"envs\": [");
  const auto r = sweep({"run", (dir / "broken.json").string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("not valid JSON"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(SweepLocal, BadNumericOptionsExit2StatingTheRuleAndWriteNothing) {
  ScratchFolder dir;
  const auto out = dir / "sw";
  const auto spec = write_spec(dir / "tiny.json", tiny_spec()).string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"run", spec, "--out", out.string(), "--jobs", "0"},
       "--jobs: must be an integer >= 1, not '0'"},
      {{"run", spec, "--out", out.string(), "--jobs", "two"},
       "--jobs: must be an integer >= 1, not 'two'"},
      {{"submit", spec, "--out", out.string(), "--dry-run", "--cpus-per-task", "0"},
       "--cpus-per-task: must be an integer >= 1, not '0'"},
      {{"submit", spec, "--out", out.string(), "--dry-run", "--max-parallel", "-1"},
       "--max-parallel: must be an integer >= 0, not '-1'"},
      // --lines is unsigned: CLI11 alone would read -1 as the largest size_t.
      {{"status", out.string(), "--lines", "-1"}, "--lines: must be an integer >= 0, not '-1'"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = sweep(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << args[0];
    EXPECT_FALSE(fs::exists(out)) << args[0] << " wrote " << out;
  }
}

TEST(SweepLocal, RunsEveryRunSkipsFinishedOnesAndWritesTheAnalysis) {
  ScratchFolder dir;
  const auto spec = write_spec(dir / "tiny.json", tiny_spec());
  const auto out = dir / "sw";
  auto r = sweep({"run", spec.string(), "--out", out.string(), "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, AllOf(HasSubstr("4 runs: 0 done already, 4 to run, 2 at a time"),
                           HasSubstr("4 completed, 0 failed"), HasSubstr("analysis in")));
  const auto plan =
      json::parse(sweep({"plan", spec.string(), "--json", "--out", out.string()}).out);
  for (const auto& run : plan["runs"]) {
    const fs::path folder = run["folder"].get<std::string>();
    const auto config = read_json(folder / "config.json");
    EXPECT_EQ(config["preset"], run["preset"]);
    EXPECT_EQ(config["seed"], run["seed"]);
    EXPECT_EQ(config["episodes"], 3);
    EXPECT_EQ(config["batch_size"], 16);
    EXPECT_EQ(read_json(folder / "summary.json")["status"], "completed");
    EXPECT_EQ(episode_rows(folder).size(), 3u);
    EXPECT_EQ(run["status"], "done");
    const auto attempts = lines_of(read_file(folder / "attempts.jsonl"));
    ASSERT_EQ(attempts.size(), 1u);
    EXPECT_EQ(json::parse(attempts[0])["exit_code"], 0);
    EXPECT_THAT(read_file(folder / "ngdqn.log"),
                AllOf(HasSubstr(": fresh\n==== "), HasSubstr("ngdqn: 3 episodes")));
  }
  EXPECT_EQ(read_json(out / "sweep.json")["runs"].size(), 4u);
  const auto groups = lines_of(read_file(out / "analysis" / "groups.csv"));
  ASSERT_EQ(groups.size(), 3u);  // header + ngdqn-cg + dqn-target
  EXPECT_THAT(groups[1], HasSubstr("CartPole-v0,ngdqn-cg,2,0,"));
  EXPECT_TRUE(fs::exists(out / "analysis" / "best100_boxplot.png"));
  EXPECT_EQ(lines_of(read_file(out / "analysis" / "runs.csv")).size(), 5u);

  // Rerun: everything is done, nothing runs again.
  const auto summary = plan["runs"][0]["folder"].get<std::string>() + "/summary.json";
  const auto before = fs::last_write_time(summary);
  r = sweep({"run", spec.string(), "--out", out.string(), "--jobs", "2", "--no-figures"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("4 runs: 4 done already, 0 to run"));
  EXPECT_EQ(fs::last_write_time(summary), before);
  for (const auto& run : plan["runs"])
    EXPECT_EQ(
        lines_of(read_file(fs::path(run["folder"].get<std::string>()) / "attempts.jsonl")).size(),
        1u);

  // A spec asking for the paper's scores gets them in the analysis; nothing runs again.
  EXPECT_THAT(read_file(out / "analysis" / "summary.md"), Not(HasSubstr("paper")));
  auto with_paper = tiny_spec();
  with_paper["paper_reference"] = true;
  write_spec(spec, with_paper);
  r = sweep({"run", spec.string(), "--out", out.string(), "--no-figures"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("4 runs: 4 done already, 0 to run"));
  EXPECT_THAT(read_file(out / "analysis" / "summary.md"),
              AllOf(HasSubstr("| paper (ngdqn.md §7) |"),
                    HasSubstr("| ≈ 200, read off the published box plot |")));
  EXPECT_EQ(fs::last_write_time(summary), before);

  // `analyze runs` reads the sweep folder directly.
  const auto a = fisherkit::test_support::run_tool(
      "analyze", {"runs", out.string(), "--out", (dir / "again").string(), "--no-figures"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(read_file(dir / "again" / "groups.csv"), read_file(out / "analysis" / "groups.csv"));

  // The same folders under another configuration are refused before anything runs.
  auto changed = tiny_spec();
  changed["episodes"] = 4;
  write_spec(spec, changed);
  r = sweep({"run", spec.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, AllOf(HasSubstr("holds a run of another configuration (episodes: 3 in the "
                                     "folder, 4 planned)"),
                           HasSubstr("CartPole-v0__ngdqn-cg__batch_size=16__seed-1")));
  EXPECT_EQ(fs::last_write_time(summary), before);
}

// A run with a time budget stops there and is done; raising the budget in the spec makes the
// same command resume it from the state saved at the stop. (100,000 CartPole episodes, eight
// steps and an update each at the least, cannot fit in the budgets on any machine.)
TEST(SweepLocal, ARunStopsAtItsTimeBudgetAndARaisedBudgetResumesIt) {
  ScratchFolder dir;
  json j = {{"name", "budget"},         {"envs", {"CartPole-v0"}},
            {"presets", {"ngdqn-cg"}},  {"seeds", {1}},
            {"episodes", 100000},       {"set", {{"hidden_layers", {256}}}},
            {"checkpoint_every", 1000}, {"time_budget", 1}};
  const auto spec = write_spec(dir / "budget.json", j);
  const auto out = dir / "sw";
  auto r = sweep({"run", spec.string(), "--out", out.string(), "--no-analysis"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 completed, 0 failed"));
  const fs::path folder = out / "runs" / "CartPole-v0__ngdqn-cg__hidden_layers=256__seed-1";
  auto summary = read_json(folder / "summary.json");
  EXPECT_EQ(summary["status"], "time_budget");
  const auto first = summary["episodes"].get<std::int64_t>();
  EXPECT_LT(first, 100000);
  auto st = status_of(out);
  EXPECT_EQ(st["counts"]["done"], 1) << st.dump();
  EXPECT_EQ(st["runs"][0]["stopped_at_budget"], true);
  r = sweep({"status", out.string()});
  EXPECT_THAT(r.out, AllOf(HasSubstr("done at the time budget (1):"),
                           HasSubstr("episodes (stopped at its time budget, 1s)")));

  r = sweep({"run", spec.string(), "--out", out.string(), "--no-analysis"});
  EXPECT_THAT(r.err, HasSubstr("1 runs: 1 done already, 0 to run"));

  j["time_budget"] = 2;
  write_spec(spec, j);
  r = sweep({"run", spec.string(), "--out", out.string(), "--no-analysis"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 completed, 0 failed"));
  summary = read_json(folder / "summary.json");
  EXPECT_GT(summary["episodes"].get<std::int64_t>(), first);
  EXPECT_GE(summary["wall_seconds"].get<double>(), 2.0);
  const auto attempts = lines_of(read_file(folder / "attempts.jsonl"));
  ASSERT_EQ(attempts.size(), 2u);
  EXPECT_EQ(json::parse(attempts[1])["mode"], "resume");
}

TEST(SweepLocal, SurvivesItsOwnKillAndResumesFromCheckpoints) {
  ScratchFolder dir;
  const auto spec = write_spec(dir / "long.json", long_spec(600));
  const auto out = dir / "sw";
  const auto run =
      out / "runs" / "CartPole-v0__ngdqn-cg__batch_size=16__learning_rate=1e-06__seed-1";
  const std::vector<std::string> args = {"run", spec.string(), "--out", out.string(),
                                         "--no-figures"};
  const auto start = [&] {
    return spawn_program(tool_path("sweep"), args, (dir / "sweep.out").string(),
                         (dir / "sweep.err").string());
  };
  const auto episodes_at_least = [&](std::size_t n) {
    return [&, n] { return fs::exists(run / "checkpoint.bin") && episode_rows(run).size() >= n; };
  };

  // 1. SIGTERM: the sweep stops its run, which records an interrupted attempt.
  pid_t pid = start();
  ASSERT_TRUE(wait_for(episodes_at_least(30), 60)) << read_file(dir / "sweep.err");
  auto st = status_of(out);
  EXPECT_EQ(st["counts"]["running"], 1) << st.dump(2);
  ::kill(pid, SIGTERM);
  auto end = fisherkit::test_support::wait_for(pid);
  EXPECT_EQ(end.exit_code, 128 + SIGTERM);
  const auto rows_at_term = episode_rows(run);
  auto attempts = lines_of(read_file(run / "attempts.jsonl"));
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(json::parse(attempts[0])["interrupted"], true);
  st = status_of(out);
  EXPECT_EQ(st["counts"]["pending"], 1) << st.dump(2);
  EXPECT_THAT(st["runs"][0]["reason"].get<std::string>(), HasSubstr("interrupted at"));

  // 2. SIGKILL: nothing is recorded, the training dies with the sweep (and lets go of the lock).
  pid = start();
  ASSERT_TRUE(wait_for(episodes_at_least(rows_at_term.size() + 20), 60))
      << read_file(dir / "sweep.err");
  ::kill(pid, SIGKILL);
  fisherkit::test_support::wait_for(pid);
  ASSERT_TRUE(wait_for([&] { return lock_free(run); }, 10)) << "ngdqn outlived its sweep";
  EXPECT_EQ(lines_of(read_file(run / "attempts.jsonl")).size(), 1u);
  st = status_of(out);
  EXPECT_EQ(st["counts"]["pending"], 1);
  EXPECT_EQ(st["counts"]["running"], 0);

  // 3. The same command again finishes it, resumed from the checkpoint each time: the episodes
  // before the first kill's checkpoint are those the first session wrote, wall times included.
  const auto r = sweep(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto log = read_file(run / "ngdqn.log");
  EXPECT_EQ(count_of(log, ": fresh\n"), 1u) << log;
  EXPECT_EQ(count_of(log, ": resume (episodes.csv holds "), 2u) << log;
  EXPECT_EQ(count_of(log, "from checkpoint.bin"), 2u) << log;
  const auto rows = episode_rows(run);
  ASSERT_EQ(rows.size(), 600u);
  const std::size_t kept = rows_at_term.size() / 5 * 5 - 5;
  ASSERT_GT(kept, 0u);
  for (std::size_t i = 0; i < kept; ++i) ASSERT_EQ(rows[i], rows_at_term[i]) << "episode " << i;
  EXPECT_EQ(read_json(run / "summary.json")["status"], "completed");
  EXPECT_EQ(status_of(out)["counts"]["done"], 1);
  EXPECT_TRUE(fs::exists(out / "analysis" / "summary.json"));
}

TEST(SweepLocal, StatusCountsDoneFailedAndPendingRunsAndShowsFailedLogs) {
  ScratchFolder dir;
  json spec = {{"name", "mixed"}, {"envs", {"CartPole-v0"}}, {"episodes", 3}};
  spec["parts"] =
      json::array({json::object({{"presets", {"dqn"}}, {"seeds", {1, 2}}}),
                   // A learning rate of 1e300 passes validation but makes the first update
                   // non-finite: ngdqn stops with a training fault (exit 1) once it runs.
                   json::object({{"presets", {"ngdqn-cg"}},
                                 {"seeds", {1}},
                                 {"set", {{"learning_rate", 1e300}, {"batch_size", 8}}}}),
                   json::object({{"presets", {"dqn-target"}}, {"seeds", {5, 6}}})});
  const auto file = write_spec(dir / "mixed.json", spec);
  const auto out = dir / "sw";
  const auto r =
      sweep({"run", file.string(), "--out", out.string(), "--match", "__(dqn|ngdqn-cg)__"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(
      r.err,
      AllOf(HasSubstr("FAILED   CartPole-v0__ngdqn-cg__batch_size=8__learning_rate=1e+300__seed-1"),
            HasSubstr("2 completed, 1 failed"), HasSubstr("analysis in")));
  const auto st = status_of(out);
  EXPECT_EQ(st["runs_total"], 5);
  EXPECT_EQ(st["counts"],
            json({{"done", 2}, {"running", 0}, {"queued", 0}, {"failed", 1}, {"pending", 2}}));
  const json failed = st["runs"][2];
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_THAT(failed["reason"].get<std::string>(), HasSubstr("training fault at 0/3 episodes"));
  EXPECT_THAT(failed["log_tail"].dump(), HasSubstr("ngdqn: training stopped: non-finite"));
  EXPECT_EQ(st["runs"][3]["reason"], "not started");

  const auto text = sweep({"status", out.string()});
  EXPECT_THAT(text.out, AllOf(HasSubstr("5 runs: 2 done, 0 running, 0 queued, 1 failed, 2 pending"),
                              HasSubstr("failed (1):\n  CartPole-v0__ngdqn-cg__"),
                              HasSubstr("    | ngdqn: training stopped"), HasSubstr("pending (2):"),
                              Not(HasSubstr("Slurm"))));
  EXPECT_EQ(sweep({"status", (dir / "nowhere").string()}).exit_code, 2);
}
