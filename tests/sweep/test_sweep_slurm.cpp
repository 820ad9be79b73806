// The Slurm backend against a real cluster: the single-node cluster of scripts/slurm-local.sh
// (CI starts it around the tests). Without a cluster these tests fail, saying how to start one;
// set FISHERKIT_SKIP_SLURM=1 to skip them on purpose (or run `ctest -LE slurm`).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include "sweep_test_support.hpp"

using namespace fisherkit::sweep_test;
using fisherkit::test_support::run_program;
using fisherkit::test_support::ScratchFolder;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

constexpr double kTimeout = 120;  // seconds any wait on the cluster may take

class SweepSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* skip = std::getenv("FISHERKIT_SKIP_SLURM");
    if (skip != nullptr && std::string(skip) == "1")
      GTEST_SKIP() << "FISHERKIT_SKIP_SLURM=1: the Slurm tests are skipped";
    const char* conf = std::getenv("SLURM_CONF");
    const std::string file = conf != nullptr && *conf ? conf : "/tmp/fisherkit-slurm/slurm.conf";
    ASSERT_TRUE(fs::exists(file)) << "no Slurm cluster: " << file
                                  << " does not exist. Start one with `bash "
                                  << "scripts/slurm-local.sh up` (as root), or set "
                                     "FISHERKIT_SKIP_SLURM=1 to skip these tests";
    ::setenv("SLURM_CONF", file.c_str(), 1);
    const auto info = slurm("sinfo", {"-h", "-o", "%T"});
    ASSERT_EQ(info.exit_code, 0) << "Slurm does not answer (SLURM_CONF=" << file
                                 << "): " << info.err
                                 << "\nStart it with `bash scripts/slurm-local.sh up`, or set "
                                    "FISHERKIT_SKIP_SLURM=1 to skip these tests";
  }

  // A failed assertion must not leave tasks of this test running on the cluster.
  void TearDown() override {
    for (const auto& job : submitted_) slurm("scancel", {job});
  }

  json submission(const fs::path& dir, std::size_t i) {
    const auto s = read_json(dir / "slurm" / "jobs.json")["submissions"].at(i);
    submitted_.push_back(s["array_job"].get<std::string>());
    submitted_.push_back(s["aggregate_job"].get<std::string>());
    return s;
  }

  std::vector<std::string> submitted_;

  static fisherkit::test_support::ToolRun slurm(const std::string& tool,
                                                const std::vector<std::string>& args) {
    for (const char* dir : {"/usr/bin/", "/usr/local/bin/"})
      if (fs::exists(std::string(dir) + tool)) return run_program(std::string(dir) + tool, args);
    return {127, 0, "", tool + " not found"};
  }

  // True once none of the jobs is in the queue any more.
  static bool gone(const std::vector<std::string>& jobs) {
    const auto q = slurm("squeue", {"-h", "-r", "-o", "%F"});
    if (q.exit_code != 0) return false;
    for (const auto& line : lines_of(q.out))
      for (const auto& j : jobs)
        if (line == j) return false;
    return true;
  }

  static json status_of(const fs::path& dir) {
    const auto r = sweep({"status", dir.string(), "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  }
};

json tiny_spec() {
  return {{"name", "tiny"},     {"envs", {"CartPole-v0"}}, {"presets", {"ngdqn-cg", "dqn-target"}},
          {"seeds", {1, 2, 3}}, {"episodes", 3},           {"set", {{"batch_size", 16}}}};
}

}  // namespace

TEST_F(SweepSlurm, ATinySweepRunsAsAJobArrayAndIsAggregated) {
  ScratchFolder dir("slurm");
  const auto spec = write_spec(dir / "tiny.json", tiny_spec());
  const auto out = dir / "sw";

  auto r = sweep({"submit", spec.string(), "--out", out.string(), "--dry-run", "--time", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr("#SBATCH --array=0-5\n"), HasSubstr("#SBATCH --time=10\n"),
                           HasSubstr("analyze runs"), HasSubstr("--dependency=afterok:ARRAY_JOB")));
  EXPECT_FALSE(fs::exists(out)) << "--dry-run writes nothing";

  r = sweep({"submit", spec.string(), "--out", out.string(), "--time", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sub = submission(out, 0);
  const auto array = sub["array_job"].get<std::string>();
  const auto aggregate = sub["aggregate_job"].get<std::string>();
  EXPECT_THAT(r.out, HasSubstr("submitted 6 runs as array job " + array));
  ASSERT_TRUE(wait_for(
      [&] {
        return gone({array, aggregate});
      },
      kTimeout))
      << sweep({"status", out.string()}).out;

  const auto st = status_of(out);
  EXPECT_EQ(st["counts"]["done"], 6) << st.dump(2);
  EXPECT_EQ(st["submissions"][0]["aggregate_state"], "COMPLETED") << st.dump(2);
  for (std::size_t i = 0; i < 6; ++i) {
    const fs::path run = out / "runs" / sub["runs"][i].get<std::string>();
    EXPECT_EQ(read_json(run / "summary.json")["status"], "completed") << run;
    EXPECT_EQ(episode_rows(run).size(), 3u);
    const auto attempt = json::parse(lines_of(read_file(run / "attempts.jsonl")).back());
    EXPECT_EQ(attempt["slurm_job"], array + "_" + std::to_string(i));
    const auto task_log =
        out / "slurm" / "submit-1" / "logs" / (array + "_" + std::to_string(i) + ".out");
    EXPECT_THAT(read_file(task_log), HasSubstr(run.filename().string() + ": completed"))
        << task_log;
  }
  const auto groups = lines_of(read_file(out / "analysis" / "groups.csv"));
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_THAT(groups[1], HasSubstr("CartPole-v0,ngdqn-cg,3,0,"));
  EXPECT_THAT(groups[2], HasSubstr("CartPole-v0,dqn-target,3,0,"));
  EXPECT_TRUE(fs::exists(out / "analysis" / "best100_boxplot.svg"));

  // Submitting again submits nothing: every run is done.
  r = sweep({"submit", spec.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("nothing to submit: of 6 runs, 6 are done"));
  EXPECT_EQ(read_json(out / "slurm" / "jobs.json")["submissions"].size(), 1u);
}

TEST_F(SweepSlurm, AFailedTaskIsShownAndOnlyItIsResubmitted) {
  ScratchFolder dir("slurm");
  json spec = {{"name", "failing"}, {"envs", {"CartPole-v0"}}, {"seeds", {1}}, {"episodes", 3}};
  // learning_rate 1e300 passes validation, and the first update is non-finite: exit 1 at run time.
  spec["parts"] =
      json::array({json::object({{"presets", {"dqn", "dqn-target"}}}),
                   json::object({{"presets", {"ngdqn-cg"}},
                                 {"set", {{"learning_rate", 1e300}, {"batch_size", 8}}}})});
  const auto file = write_spec(dir / "failing.json", spec);
  const auto out = dir / "sw";
  auto r = sweep({"submit", file.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sub = submission(out, 0);
  const auto array = sub["array_job"].get<std::string>();
  const auto aggregate = sub["aggregate_job"].get<std::string>();
  // The aggregation waits for every task to succeed; one failed, so Slurm drops it.
  ASSERT_TRUE(wait_for(
      [&] {
        return gone({array, aggregate});
      },
      kTimeout))
      << sweep({"status", out.string()}).out;

  auto st = status_of(out);
  EXPECT_EQ(st["counts"]["done"], 2) << st.dump(2);
  EXPECT_EQ(st["counts"]["failed"], 1) << st.dump(2);
  const json failed = st["runs"][2];
  EXPECT_EQ(failed["name"], "CartPole-v0__ngdqn-cg__batch_size=8__learning_rate=1e+300__seed-1");
  EXPECT_THAT(failed["log_tail"].dump(), HasSubstr("training stopped: non-finite"));
  EXPECT_THAT(st["submissions"][0]["aggregate_state"].get<std::string>(),
              AllOf(HasSubstr("CANCELLED"), HasSubstr("DependencyNeverSatisfied")));
  EXPECT_FALSE(fs::exists(out / "analysis"));
  const auto text = sweep({"status", out.string()}).out;
  EXPECT_THAT(text, AllOf(HasSubstr("1 failed"), HasSubstr("| ngdqn: training stopped"),
                          HasSubstr("Slurm submission 1")));
  // The task's own log says which run failed and how.
  EXPECT_THAT(read_file(out / "slurm" / "submit-1" / "logs" / (array + "_2.out")),
              HasSubstr("ngdqn ended with exit status 1"));

  // Submitting again sends only the failed run.
  r = sweep({"submit", file.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto again = submission(out, 1);
  EXPECT_EQ(again["runs"], json({failed["name"]}));
  ASSERT_TRUE(wait_for(
      [&] {
        return gone(
            {again["array_job"].get<std::string>(), again["aggregate_job"].get<std::string>()});
      },
      kTimeout));
  st = status_of(out);
  EXPECT_EQ(st["counts"]["failed"], 1);  // deterministic: it fails again
  EXPECT_EQ(lines_of(read_file(out / "runs" / failed["name"].get<std::string>() / "attempts.jsonl"))
                .size(),
            2u);
}

TEST_F(SweepSlurm, ScancelledRunsArePendingAndResumeWhenResubmitted) {
  ScratchFolder dir("slurm");
  const json spec = {
      {"name", "long"},          {"envs", {"CartPole-v0"}},
      {"presets", {"ngdqn-cg"}}, {"seeds", {1, 2}},
      {"episodes", 5000},        {"set", {{"batch_size", 16}, {"learning_rate", 1e-6}}},
      {"checkpoint_every", 5}};
  const auto file = write_spec(dir / "long.json", spec);
  const auto out = dir / "sw";
  auto r = sweep({"submit", file.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sub = submission(out, 0);
  const auto array = sub["array_job"].get<std::string>();
  const auto aggregate = sub["aggregate_job"].get<std::string>();
  std::vector<fs::path> runs;
  for (const auto& n : sub["runs"]) runs.push_back(out / "runs" / n.get<std::string>());
  const auto training = [&](std::size_t episodes) {
    return [&, episodes] {
      for (const auto& run : runs)
        if (!fs::exists(run / "checkpoint.bin") || episode_rows(run).size() < episodes)
          return false;
      return true;
    };
  };
  ASSERT_TRUE(wait_for(training(10), kTimeout)) << sweep({"status", out.string()}).out;
  auto st = status_of(out);
  EXPECT_EQ(st["counts"]["running"], 2) << st.dump(2);

  ASSERT_EQ(slurm("scancel", {array}).exit_code, 0);
  ASSERT_TRUE(wait_for([&] { return gone({array, aggregate}); }, kTimeout));
  ASSERT_TRUE(wait_for([&] { return lock_free(runs[0]) && lock_free(runs[1]); }, 30));
  st = status_of(out);
  EXPECT_EQ(st["counts"]["pending"], 2) << st.dump(2);
  EXPECT_EQ(st["counts"]["running"], 0);
  for (const auto& run : runs) {
    const auto attempt = json::parse(lines_of(read_file(run / "attempts.jsonl")).back());
    EXPECT_EQ(attempt["interrupted"], true) << attempt.dump();
  }

  // Resubmitted, both resume from their checkpoints; then the test cancels them for good.
  r = sweep({"submit", file.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto again = submission(out, 1);
  EXPECT_EQ(again["runs"], sub["runs"]);
  ASSERT_TRUE(wait_for(
      [&] {
        for (const auto& run : runs)
          if (count_of(read_file(run / "ngdqn.log"), "from checkpoint.bin") < 1) return false;
        return true;
      },
      kTimeout));
  ASSERT_EQ(slurm("scancel", {again["array_job"].get<std::string>()}).exit_code, 0);
  ASSERT_TRUE(wait_for(
      [&] {
        return gone(
            {again["array_job"].get<std::string>(), again["aggregate_job"].get<std::string>()});
      },
      kTimeout));
  ASSERT_TRUE(wait_for([&] { return lock_free(runs[0]) && lock_free(runs[1]); }, 30));
  for (const auto& run : runs)
    EXPECT_THAT(read_file(run / "ngdqn.log"), AllOf(HasSubstr(": fresh"), HasSubstr(": resume")));
}
