// The `analyze` executable: exit codes and messages, run as a user would.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "fisherkit/test_support/run_tool.hpp"

using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;

namespace {

fisherkit::test_support::ToolRun analyze(const std::string& arguments) {
  return fisherkit::test_support::run_tool("analyze", fisherkit::test_support::words(arguments));
}

void write_study(const std::filesystem::path& dir) {
  write_file(dir / "per_update.csv",
             "update,episode,method,step_norm,angle_to_exact,relative_residual,iterations,"
             "operator_applications,seconds\n"
             "0,0,gauss-jordan,1,0,1e-15,1,0,0.04\n0,0,cg,0.9,0.05,1e-4,10,10,0.001\n"
             "1,0,gauss-jordan,2,0,1e-15,1,0,0.03\n1,0,cg,1.8,0.04,1e-4,12,12,0.002\n");
  write_file(dir / "eigen.csv",
             "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,"
             "lambda_max_paper,power_operator_applications,lanczos_operator_applications,"
             "paper_operator_applications,exact_step_norm\n"
             "0,6,80,79.9,80,79,20,30,4000,1\n1,6,90,89.5,90,0,25,30,10000,2\n");
}

}  // namespace

TEST(AnalyzeCommand, UsageErrorsExitWithTwo) {
  ScratchFolder dir;
  EXPECT_EQ(analyze("").exit_code, 2);
  EXPECT_EQ(analyze("frobnicate").exit_code, 2);
  const auto no_out = analyze("runs " + dir.path().string());
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_THAT(no_out.err, HasSubstr("--out"));
  const auto no_window = analyze("runs " + dir.path().string() + " --out x --window 0");
  EXPECT_EQ(no_window.exit_code, 2);
  EXPECT_THAT(no_window.err, HasSubstr("--window: must be an integer >= 1, not '0'"));
  EXPECT_EQ(analyze("--help").exit_code, 0);
}

TEST(AnalyzeCommand, InversionRedrawsSummaryAndFigures) {
  ScratchFolder dir;
  write_study(dir / "study");
  const auto o = analyze("inversion " + (dir / "study").string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* f : {"summary.json", "summary.md", "inversion.png", "inversion.svg",
                        "inversion.gp", "lambda_max_estimators.png", "lambda_max_estimators.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "study" / f)) << f;
  }
  EXPECT_THAT(o.out, HasSubstr("| cg |"));
  const auto elsewhere = analyze("inversion " + (dir / "study").string() + " --no-figures --out " +
                                 (dir / "tables").string());
  ASSERT_EQ(elsewhere.exit_code, 0) << elsewhere.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "tables" / "summary.md"));
  EXPECT_FALSE(std::filesystem::exists(dir / "tables" / "inversion.png"));
}

TEST(AnalyzeCommand, BadInversionInputExitsWithTwoNamingFileLineAndColumn) {
  ScratchFolder dir;
  const auto missing = analyze("inversion " + (dir / "nothing").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("nothing: not a folder"));
  write_study(dir / "study");
  write_file(dir / "study" / "summary.md", "earlier");
  write_file(dir / "study" / "eigen.csv",
             "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,"
             "lambda_max_paper,power_operator_applications,lanczos_operator_applications,"
             "paper_operator_applications,exact_step_norm\n0,6,eighty,1,1,1,1,1,1,1\n");
  const auto bad = analyze("inversion " + (dir / "study").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err,
              HasSubstr("eigen.csv:2: column 'lambda_max_exact': 'eighty' is not a number"));
  EXPECT_EQ(read_file(dir / "study" / "summary.md"), "earlier");
}

TEST(AnalyzeCommand, AMissingGnuplotExitsWithThreeAfterWritingTheTables) {
  ScratchFolder dir;
  write_study(dir / "study");
  const auto o = analyze("inversion " + (dir / "study").string() + " --gnuplot " +
                         (dir / "no-gnuplot").string());
  EXPECT_EQ(o.exit_code, 3);
  EXPECT_THAT(o.err, HasSubstr("cannot run"));
  EXPECT_TRUE(std::filesystem::exists(dir / "study" / "summary.json"));
}

TEST(AnalyzeCommand, RunsSummarisesRunFoldersAndRejectsBadOnes) {
  ScratchFolder dir;
  for (int seed : {1, 2}) {
    const auto run = dir / ("run" + std::to_string(seed));
    write_file(run / "config.json",
               "{\"preset\": \"ngdqn-cg\", \"env\": \"CartPole-v0\", \"seed\": " +
                   std::to_string(seed) + "}");
    std::string csv = "episode,steps,return\n";
    for (int i = 1; i <= 120; ++i) csv += std::to_string(i) + ",10," + std::to_string(i) + "\n";
    write_file(run / "episodes.csv", csv);
  }
  const auto o = analyze((dir / "run1").string().insert(0, "runs ") + " " +
                         (dir / "run2").string() + " --out " + (dir / "out").string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(read_file(dir / "out" / "groups.csv"), HasSubstr("CartPole-v0,ngdqn-cg,2,2,70.5"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "best100_boxplot.png"));
  write_file(dir / "run2" / "episodes.csv", "episode,steps,return\n1,10\n");
  const auto bad = analyze("runs " + (dir / "run1").string() + " " + (dir / "run2").string() +
                           " --out " + (dir / "out").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("episodes.csv:2: expected 3 fields"));
  EXPECT_THAT(read_file(dir / "out" / "groups.csv"), HasSubstr("70.5"));
}

TEST(AnalyzeCommand, PaperReferenceAddsThePapersScoresAndNeedsItsWindow) {
  ScratchFolder dir;
  const auto run = dir / "run1";
  write_file(run / "config.json", R"({"preset": "ngdqn-cg", "env": "CartPole-v0", "seed": 1})");
  std::string csv = "episode,steps,return\n";
  for (int i = 1; i <= 120; ++i) csv += std::to_string(i) + ",10,200\n";
  write_file(run / "episodes.csv", csv);
  const auto o =
      analyze("runs " + run.string() + " --out " + (dir / "out").string() + " --paper-reference");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("| ≈ 200, read off the published box plot |"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "best100_paper.dat"));
  const auto bad = analyze("runs " + run.string() + " --out " + (dir / "other").string() +
                           " --paper-reference --window 50");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--paper-reference compares best 100-episode averages"));
  EXPECT_FALSE(std::filesystem::exists(dir / "other"));
}
