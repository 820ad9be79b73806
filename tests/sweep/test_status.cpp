// A run's state from its folder and the queue: done, running, queued, failed or pending.
#include "fisherkit/sweep/status.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include "fisherkit/test_support/scratch_folder.hpp"

namespace fsw = fisherkit::sweep;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

namespace {

fsw::PlannedRun a_run() {
  const auto plan = fsw::make_plan(fsw::parse_spec(
      {{"envs", {"CartPole-v0"}}, {"presets", {"dqn"}}, {"seeds", {1}}, {"episodes", 10}}));
  return plan.runs.at(0);
}

fsw::Attempt ended(std::optional<int> code, std::optional<int> signal, bool interrupted) {
  fsw::Attempt a;
  a.mode = "fresh";
  a.ended = "2024-01-01T00:00:00Z";
  a.exit_code = code;
  a.signal = signal;
  a.interrupted = interrupted;
  return a;
}

}  // namespace

TEST(SweepStatus, ClassifiesFromTheFolderAndTheQueue) {
  const auto run = a_run();
  const auto status = [&](const fsw::RunFolderState& f,
                          std::optional<fsw::QueueState> q = std::nullopt) {
    return fsw::classify(run, f, q);
  };
  fsw::RunFolderState f;
  EXPECT_EQ(status(f).status, fsw::RunStatus::pending);
  EXPECT_EQ(status(f).reason, "not started");
  EXPECT_EQ(status(f, fsw::QueueState{"PENDING", "Resources", "7_1"}).status,
            fsw::RunStatus::queued);
  EXPECT_EQ(status(f, fsw::QueueState{"RUNNING", "None", "7_1"}).status, fsw::RunStatus::running);

  f.exists = f.has_config = true;
  f.episodes_done = 4;
  f.checkpoint = true;
  f.last_attempt = ended(std::nullopt, SIGTERM, true);
  auto r = status(f);
  EXPECT_EQ(r.status, fsw::RunStatus::pending);
  EXPECT_EQ(r.reason, "interrupted at 4/10 episodes, resumes from its checkpoint");

  f.locked = true;
  f.lock_holder = "pid 5 on host";
  EXPECT_EQ(status(f).status, fsw::RunStatus::running);
  EXPECT_THAT(status(f).reason, HasSubstr("pid 5 on host"));
  f.locked = false;

  f.last_attempt = ended(1, std::nullopt, false);
  r = status(f);
  EXPECT_EQ(r.status, fsw::RunStatus::failed);
  EXPECT_THAT(r.reason, HasSubstr("ngdqn ended with exit status 1 at 4/10 episodes"));
  f.last_attempt = ended(std::nullopt, SIGKILL, false);
  EXPECT_THAT(status(f).reason, HasSubstr("signal 9"));

  f.last_attempt.reset();
  f.summary_status = "fault";
  f.summary_message = "non-finite TD loss (update 1, episode 0)";
  EXPECT_EQ(status(f).status, fsw::RunStatus::failed);
  EXPECT_THAT(status(f).reason, HasSubstr("non-finite TD loss"));

  f.summary_status = "completed";
  f.completed = true;
  EXPECT_EQ(status(f).status, fsw::RunStatus::done);
  // A Slurm task still listed for a finished run does not make it running again.
  EXPECT_EQ(status(f, fsw::QueueState{"RUNNING", "None", "7_1"}).status, fsw::RunStatus::done);

  fsw::RunFolderState other;
  other.exists = other.has_config = true;
  other.config_difference = "episodes: 3 in the folder, 10 planned";
  EXPECT_EQ(status(other).status, fsw::RunStatus::failed);
  EXPECT_THAT(status(other).reason, HasSubstr("another configuration: episodes: 3"));
}

TEST(SweepStatus, InspectsARunFolder) {
  ScratchFolder dir;
  const auto run = a_run();
  const auto folder = dir / run.name;
  EXPECT_FALSE(fsw::inspect_run(folder, run).exists);
  write_file(folder / "config.json", run.config_json.dump());
  write_file(folder / "episodes.csv", "episode,steps,return\n0,1,1\n1,1,1\n");
  write_file(folder / "summary.json", json{{"status", "running"}, {"episodes", 2}}.dump());
  auto s = fsw::inspect_run(folder, run);
  EXPECT_TRUE(s.has_config);
  EXPECT_EQ(s.config_difference, "");
  EXPECT_EQ(s.episodes_done, 2);
  EXPECT_FALSE(s.completed);
  write_file(folder / "summary.json", json{{"status", "completed"}, {"episodes", 10}}.dump());
  EXPECT_TRUE(fsw::inspect_run(folder, run).completed);

  auto changed = run.config_json;
  changed["episodes"] = 3;
  write_file(folder / "config.json", changed.dump());
  s = fsw::inspect_run(folder, run);
  EXPECT_EQ(s.config_difference, "episodes: 3 in the folder, 10 planned");
  EXPECT_FALSE(s.completed);

  write_file(folder / "attempts.jsonl", ended(0, std::nullopt, false).to_json().dump() + "\n" +
                                            ended(2, std::nullopt, false).to_json().dump() + "\n");
  s = fsw::inspect_run(folder, run);
  ASSERT_TRUE(s.last_attempt);
  EXPECT_EQ(s.last_attempt->exit_code, 2);
}

// A run stopped by its time budget is done while the spec asks for that budget, and pending again
// (to be resumed) once the spec raises it or drops it.
TEST(SweepStatus, ARunStoppedAtItsTimeBudgetIsDone) {
  ScratchFolder dir;
  const auto plan = fsw::make_plan(fsw::parse_spec({{"envs", {"CartPole-v0"}},
                                                    {"presets", {"dqn"}},
                                                    {"seeds", {1}},
                                                    {"episodes", 10},
                                                    {"time_budget", 60}}));
  auto run = plan.runs.at(0);
  const auto folder = dir / run.name;
  write_file(folder / "config.json", run.config_json.dump());
  write_file(folder / "episodes.csv", "episode,steps,return\n0,1,1\n1,1,1\n2,1,1\n");
  write_file(folder / "summary.json",
             json{{"status", "time_budget"}, {"episodes", 3}, {"wall_seconds", 60.4}}.dump());
  auto s = fsw::inspect_run(folder, run);
  EXPECT_TRUE(s.completed);
  EXPECT_TRUE(s.stopped_at_budget);
  const auto report = fsw::classify(run, s, std::nullopt);
  EXPECT_EQ(report.status, fsw::RunStatus::done);
  EXPECT_EQ(report.reason, "3/10 episodes (stopped at its time budget, 1m00s)");

  run.time_budget_seconds = 7200;  // raised
  s = fsw::inspect_run(folder, run);
  EXPECT_FALSE(s.completed);
  EXPECT_EQ(s.training_seconds, 60.4);
  EXPECT_EQ(fsw::classify(run, s, std::nullopt).status, fsw::RunStatus::pending);
  // The training time it has used counts only when a checkpoint carries it on.
  EXPECT_EQ(fsw::classify(run, s, std::nullopt).reason,
            "partly done: 3/10 episodes, restarts (no checkpoint)");
  write_file(folder / "checkpoint.bin", "x");
  s = fsw::inspect_run(folder, run);
  EXPECT_EQ(fsw::classify(run, s, std::nullopt).reason,
            "partly done: 3/10 episodes (1m00s of its 2h00m time budget), resumes from its "
            "checkpoint");
  write_file(folder / "summary.json",
             json{{"status", "running"}, {"episodes", 3}, {"wall_seconds", 3000}}.dump());
  EXPECT_EQ(fsw::classify(run, fsw::inspect_run(folder, run), std::nullopt).reason,
            "partly done: 3/10 episodes (50m00s of its 2h00m time budget), resumes from its "
            "checkpoint");
  run.time_budget_seconds = 0;  // dropped
  EXPECT_FALSE(fsw::inspect_run(folder, run).completed);
}

TEST(SweepStatus, TailsTheLastLinesOfALog) {
  ScratchFolder dir;
  write_file(dir / "log", "a\nb\nprogress 1\rprogress 2\nc\n\n");
  EXPECT_THAT(fsw::tail_lines(dir / "log", 3), ElementsAre("b", "progress 2", "c"));
  EXPECT_TRUE(fsw::tail_lines(dir / "missing", 3).empty());
}

TEST(SweepStatus, AttemptsRoundTripThroughJson) {
  auto a = ended(std::nullopt, SIGTERM, true);
  a.slurm_job = "12_3";
  a.seconds = 1.5;
  const auto b = fsw::Attempt::from_json(json::parse(a.to_json().dump()));
  EXPECT_EQ(b.signal, SIGTERM);
  EXPECT_FALSE(b.exit_code);
  EXPECT_TRUE(b.interrupted);
  EXPECT_EQ(b.slurm_job, "12_3");
  EXPECT_EQ(b.seconds, 1.5);
  EXPECT_TRUE(fsw::interrupting_signal(SIGHUP));
  EXPECT_FALSE(fsw::interrupting_signal(SIGKILL));
}
