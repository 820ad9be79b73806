// The Slurm backend's pure parts: the job-array and aggregation scripts, and reading what sbatch
// and squeue print (the real cluster is exercised by the `slurm`-labelled tests).
#include "fisherkit/sweep/slurm.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fsw = fisherkit::sweep;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

fsw::Plan tiny(bool paper_reference = false) {
  return fsw::make_plan(fsw::parse_spec({{"envs", {"CartPole-v0"}},
                                         {"presets", {"ngdqn-cg", "dqn"}},
                                         {"seeds", {1, 2, 3}},
                                         {"episodes", 3},
                                         {"paper_reference", paper_reference}},
                                        "tiny spec"));
}

std::vector<const fsw::PlannedRun*> all(const fsw::Plan& p) {
  return fsw::select_runs(p, std::nullopt);
}

}  // namespace

TEST(SweepSlurmScripts, OneArrayTaskPerRunWithPerTaskLogs) {
  const auto plan = tiny();
  fsw::SlurmOptions o;
  o.partition = "gpu";
  o.time = "04:00:00";
  o.mem = "2G";
  o.cpus_per_task = 2;
  o.max_parallel = 3;
  o.sbatch_args = {"--account=rl", "--qos=long"};
  const auto s =
      fsw::make_submission(plan, all(plan), "/data/sw", 2, o, "/opt/bin/sweep", "/opt/bin/analyze");
  EXPECT_EQ(s.folder, "/data/sw/slurm/submit-2");
  EXPECT_EQ(s.runs.size(), 6u);
  EXPECT_THAT(s.array_script,
              AllOf(HasSubstr("#!/bin/bash\n"), HasSubstr("#SBATCH --job-name=sweep-tiny_spec\n"),
                    HasSubstr("#SBATCH --array=0-5%3\n"),
                    HasSubstr("#SBATCH --output=/data/sw/slurm/submit-2/logs/%A_%a.out\n"),
                    HasSubstr("#SBATCH --cpus-per-task=2\n"), HasSubstr("#SBATCH --mem=2G\n"),
                    HasSubstr("#SBATCH --partition=gpu\n"), HasSubstr("#SBATCH --time=04:00:00\n"),
                    HasSubstr("#SBATCH --account=rl\n#SBATCH --qos=long\n"),
                    HasSubstr("runs=(\n  CartPole-v0__ngdqn-cg__seed-1\n"),
                    HasSubstr("  CartPole-v0__dqn__seed-3\n)\n"),
                    HasSubstr("exec /opt/bin/sweep task /data/sw/slurm/submit-2/spec.json --out "
                              "/data/sw --run \"${runs[$SLURM_ARRAY_TASK_ID]}\"\n")));
  // Every #SBATCH line comes before the first command (sbatch stops reading them there).
  const auto first_command = s.array_script.find("\nset -euo");
  EXPECT_EQ(s.array_script.find("#SBATCH", first_command), std::string::npos);

  EXPECT_THAT(s.aggregate_script,
              AllOf(HasSubstr("#SBATCH --job-name=sweep-tiny_spec-analysis\n"),
                    HasSubstr("#SBATCH --output=/data/sw/slurm/submit-2/logs/aggregate_%j.out\n"),
                    HasSubstr("#SBATCH --partition=gpu\n"), HasSubstr("#SBATCH --account=rl\n"),
                    Not(HasSubstr("--mem")), Not(HasSubstr("--array")),
                    HasSubstr("exec /opt/bin/analyze runs /data/sw --out /data/sw/analysis\n")));
  EXPECT_EQ(s.aggregate_sbatch,
            (std::vector<std::string>{"--parsable", "--kill-on-invalid-dep=yes"}));
}

TEST(SweepSlurmScripts, TheAggregationSetsThePapersScoresWhenTheSpecAsks) {
  const auto plan = tiny(true);
  const auto s = fsw::make_submission(plan, all(plan), "/data/sw", 1, {}, "/opt/bin/sweep",
                                      "/opt/bin/analyze");
  EXPECT_THAT(s.aggregate_script,
              HasSubstr("exec /opt/bin/analyze runs /data/sw --out /data/sw/analysis "
                        "--paper-reference\n"));
}

TEST(SweepSlurmScripts, QuotesPathsForBash) {
  EXPECT_EQ(fsw::shell_quote("/plain/path-1_x.json"), "/plain/path-1_x.json");
  EXPECT_EQ(fsw::shell_quote("/with space/it's"), "'/with space/it'\\''s'");
  EXPECT_EQ(fsw::shell_quote(""), "''");
}

TEST(SweepSlurmScripts, ReadsWhatSbatchAndSqueuePrint) {
  EXPECT_EQ(fsw::parse_sbatch_id("1234\n"), "1234");
  EXPECT_EQ(fsw::parse_sbatch_id("1234;cluster\n"), "1234");
  EXPECT_EQ(fsw::parse_sbatch_id("sbatch: error: Batch job submission failed\n"), "");

  const auto q =
      fsw::parse_squeue("7|0|RUNNING|None\n7|2|PENDING|Resources\n9|N/A|PENDING|Dependency\n\n");
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[1].job, "7");
  EXPECT_EQ(q[1].task, "2");
  EXPECT_EQ(q[1].state, "PENDING");
  EXPECT_EQ(q[2].reason, "Dependency");

  std::vector<fsw::RecordedSubmission> subs(2);
  subs[0] = {1, "5", "6", {"a", "b", "c"}, "t"};
  subs[1] = {2, "7", "9", {"c", "d", "e"}, "t"};
  const auto by_run = fsw::queue_by_run(subs, q);
  ASSERT_EQ(by_run.size(), 2u);
  EXPECT_EQ(by_run.at("c").state, "RUNNING");
  EXPECT_EQ(by_run.at("c").task_id, "7_0");
  EXPECT_EQ(by_run.at("e").state, "PENDING");
  EXPECT_EQ(by_run.count("a"), 0u);
}
