#include "fisherkit/analysis/runs.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fisherkit/analysis/csv.hpp"
#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/gnuplot.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

namespace fa = fisherkit::analysis;
using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

namespace {

const char* kEpisodesHeader =
    "episode,steps,return,epsilon,learning_rate,damping,solver_iterations,solve_seconds,"
    "wall_seconds\n";

// A run folder whose episode i (1-based) returns `return_of(i)`.
template <class F>
std::filesystem::path write_run(const std::filesystem::path& dir, const std::string& preset,
                                int seed, int episodes, F return_of,
                                const std::string& env = "CartPole-v0") {
  const auto folder = dir / (preset + "_seed" + std::to_string(seed));
  write_file(folder / "config.json", Json{{"preset", preset}, {"env", env}, {"seed", seed}}.dump());
  std::string csv = kEpisodesHeader;
  for (int i = 1; i <= episodes; ++i) {
    char line[256];
    std::snprintf(line, sizeof line, "%d,%d,%.17g,0.5,0.01,6,12,0.002,%d\n", i, 10, return_of(i),
                  i);
    csv += line;
  }
  write_file(folder / "episodes.csv", csv);
  return folder;
}

// Two presets by three seeds: ngdqn-cg returns i + 10·seed over 150 episodes (best window: the
// last, 100.5 + 10·seed); dqn returns 2·seed every episode of 120 (best 2·seed).
std::vector<std::filesystem::path> write_two_presets(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> folders;
  for (int seed = 1; seed <= 3; ++seed) {
    folders.push_back(write_run(dir, "dqn", seed, 120, [&](int) { return 2.0 * seed; }));
    folders.push_back(write_run(dir, "ngdqn-cg", seed, 150,
                                [&](int i) { return static_cast<double>(i + 10 * seed); }));
  }
  return folders;
}

fa::RunsOptions into(const std::filesystem::path& out, bool figures = false) {
  fa::RunsOptions options;
  options.out_dir = out;
  options.figures = figures;
  return options;
}

std::string input_error(const std::filesystem::path& folder) {
  try {
    fa::read_run(folder);
  } catch (const fa::InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace

TEST(RunsSummary, ScoresEachRunWithGymsRuleAndSummarisesEachPresetAcrossSeeds) {
  ScratchFolder dir;
  const auto folders = write_two_presets(dir.path());
  std::vector<fa::RunData> runs;
  for (const auto& f : folders) runs.push_back(fa::read_run(f));
  const auto analysis = fa::analyze_runs(runs);
  ASSERT_EQ(analysis.runs.size(), 6u);
  EXPECT_EQ(analysis.runs[1].label, "ngdqn-cg_seed1");
  EXPECT_DOUBLE_EQ(*analysis.runs[1].best_average, 110.5);
  EXPECT_EQ(analysis.runs[1].episodes, 150u);
  EXPECT_DOUBLE_EQ(analysis.runs[1].total_steps, 1500.0);
  EXPECT_NEAR(analysis.runs[1].mean_solve_seconds, 0.002, 1e-15);
  ASSERT_EQ(analysis.groups.size(), 2u);
  // The paper's order: NGDQN presets before DQN ones.
  const auto& ng = analysis.groups[0];
  EXPECT_EQ(ng.preset, "ngdqn-cg");
  EXPECT_EQ(ng.env, "CartPole-v0");
  EXPECT_EQ(ng.runs, 3u);
  EXPECT_EQ(ng.scored_runs, 3u);
  EXPECT_DOUBLE_EQ(ng.best_average.mean, 120.5);
  EXPECT_DOUBLE_EQ(ng.best_average.median, 120.5);
  EXPECT_DOUBLE_EQ(ng.best_average.q1, 115.5);
  EXPECT_DOUBLE_EQ(ng.best_average.q3, 125.5);
  const auto& dqn = analysis.groups[1];
  EXPECT_EQ(dqn.preset, "dqn");
  EXPECT_DOUBLE_EQ(dqn.best_average.mean, 4.0);
  EXPECT_DOUBLE_EQ(dqn.best_average.min, 2.0);
  EXPECT_DOUBLE_EQ(dqn.best_average.max, 6.0);
}

TEST(RunsSummary, WritesCsvMarkdownAndJsonTables) {
  ScratchFolder dir;
  const auto folders = write_two_presets(dir.path());
  const auto out = dir / "summary";
  const auto report = fa::summarize_runs(folders, into(out));
  const auto groups = fa::CsvTable::read(out / "groups.csv", {"env", "preset", "mean", "iqr"});
  ASSERT_EQ(groups.rows(), 2u);
  EXPECT_EQ(groups.text(0, groups.column("preset")), "ngdqn-cg");
  EXPECT_DOUBLE_EQ(groups.number(0, groups.column("iqr")), 10.0);
  EXPECT_DOUBLE_EQ(groups.number(1, groups.column("median")), 4.0);
  const auto runs = fa::CsvTable::read(out / "runs.csv", {"label", "best_average", "seed"});
  ASSERT_EQ(runs.rows(), 6u);
  EXPECT_EQ(runs.text(5, runs.column("label")), "ngdqn-cg_seed3");
  EXPECT_DOUBLE_EQ(runs.number(5, runs.column("best_average")), 130.5);
  EXPECT_EQ(runs.text(5, runs.column("seed")), "3");
  const Json j = Json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(j, report.summary);
  EXPECT_EQ(j["groups"][0]["best_average"]["median"], 120.5);
  EXPECT_EQ(j["runs"][0]["best_average"], 2.0);
  const std::string md = read_file(out / "summary.md");
  EXPECT_THAT(
      md,
      HasSubstr(
          "| CartPole-v0 | ngdqn-cg | 3 | 120.5 | 120.5 | 10 [115.5, 125.5] | 110.5 | 130.5 |"));
}

TEST(RunsSummary, RunsWithFewerThanAWindowOfEpisodesHaveNoScore) {
  ScratchFolder dir;
  const std::vector<std::filesystem::path> folders = {
      write_run(dir.path(), "dqn", 1, 99, [](int) { return 200.0; }),
      write_run(dir.path(), "dqn", 2, 100, [](int) { return 20.0; })};
  const auto report = fa::summarize_runs(folders, into(dir / "out"));
  EXPECT_FALSE(report.analysis.runs[0].best_average.has_value());
  EXPECT_EQ(report.analysis.groups[0].runs, 2u);
  EXPECT_EQ(report.analysis.groups[0].scored_runs, 1u);
  EXPECT_DOUBLE_EQ(report.analysis.groups[0].best_average.median, 20.0);
  EXPECT_TRUE(report.summary["runs"][0]["best_average"].is_null());
  EXPECT_THAT(read_file(dir / "out" / "summary.md"), HasSubstr("– (fewer than 100 episodes)"));
  EXPECT_THAT(read_file(dir / "out" / "summary.md"), HasSubstr("| 1 of 2 |"));
}

TEST(RunsSummary, CrossChecksTheBestAverageOfSummaryJson) {
  ScratchFolder dir;
  const auto good = write_run(dir.path(), "dqn", 1, 150, [](int i) { return double(i); });
  write_file(
      good / "summary.json",
      R"({"best_100_episode_average": 100.5, "episodes": 150, "total_steps": 1500, "wall_seconds": 12.5})");
  const auto off = write_run(dir.path(), "dqn", 2, 150, [](int i) { return double(i); });
  // Baselines' off-by-one (last window left out) would give 99.5.
  write_file(off / "summary.json", R"({"best_100_episode_average": 99.5})");
  // A live run's summary.json lags its episodes.csv: a different episode count is no mismatch.
  const auto live = write_run(dir.path(), "dqn", 3, 150, [](int i) { return double(i); });
  write_file(live / "summary.json", R"({"best_100_episode_average": 90.5, "episodes": 140})");
  const auto analysis =
      fa::analyze_runs({fa::read_run(good), fa::read_run(off), fa::read_run(live)});
  EXPECT_TRUE(analysis.runs[0].reported_compared);
  EXPECT_TRUE(analysis.runs[0].reported_agrees);
  EXPECT_TRUE(analysis.runs[1].reported_compared);
  EXPECT_FALSE(analysis.runs[1].reported_agrees);
  EXPECT_DOUBLE_EQ(*analysis.runs[1].reported_best_average, 99.5);
  EXPECT_FALSE(analysis.runs[2].reported_compared);
  EXPECT_TRUE(analysis.runs[2].reported_agrees);
  const std::string md = fa::runs_markdown(analysis);
  EXPECT_THAT(md, HasSubstr("**differs: 99.5**"));
  EXPECT_THAT(md, HasSubstr("not compared"));
}

TEST(RunsSummary, WallTimeIsTheLastCumulativeWallSecondsOfEpisodesCsv) {
  ScratchFolder dir;
  // write_run's wall_seconds column is the episode number: 150 after the last episode.
  const auto run = write_run(dir.path(), "dqn", 1, 150, [](int i) { return double(i); });
  write_file(run / "summary.json", R"({"wall_seconds": 12.5})");
  EXPECT_DOUBLE_EQ(*fa::analyze_runs({fa::read_run(run)}).runs[0].wall_seconds, 150.0);
  write_file(run / "episodes.csv", "episode,steps,return\n1,10,5\n");
  EXPECT_DOUBLE_EQ(*fa::analyze_runs({fa::read_run(run)}).runs[0].wall_seconds, 12.5);
  std::filesystem::remove(run / "summary.json");
  EXPECT_FALSE(fa::analyze_runs({fa::read_run(run)}).runs[0].wall_seconds.has_value());
}

TEST(RunsInput, NamesTheMissingOrMalformedFile) {
  ScratchFolder dir;
  EXPECT_THAT(input_error(dir / "nowhere"), HasSubstr("nowhere: not a folder"));
  const auto run = write_run(dir.path(), "dqn", 1, 3, [](int) { return 1.0; });
  std::filesystem::remove(run / "config.json");
  EXPECT_THAT(input_error(run), HasSubstr("config.json: no such file"));
  write_file(run / "config.json", R"({"preset": "dqn", "seed": 1})");
  EXPECT_THAT(input_error(run), HasSubstr("config.json: no \"env\" field"));
  write_file(run / "config.json", R"({"preset": "dqn", "env": 3, "seed": 1})");
  EXPECT_THAT(input_error(run), HasSubstr("\"env\" must be a non-empty string"));
  write_file(run / "config.json", R"({"preset": "dqn", "env": "CartPole-v0"})");
  EXPECT_THAT(input_error(run), HasSubstr("config.json: no \"seed\" field"));
  write_file(run / "config.json", "{");
  EXPECT_THAT(input_error(run), HasSubstr("config.json: not valid JSON"));
  write_file(run / "config.json", R"({"preset": "dqn", "env": "CartPole-v0", "seed": 1})");
  write_file(run / "episodes.csv", "episode,steps\n1,10\n");
  EXPECT_THAT(input_error(run), HasSubstr("episodes.csv: missing column 'return'"));
  write_file(run / "episodes.csv", "episode,steps,return\n1,10,5\n2,10,abc\n");
  EXPECT_THAT(input_error(run),
              HasSubstr("episodes.csv:3: column 'return': 'abc' is not a number"));
  write_file(run / "episodes.csv", "episode,steps,return\n1,10,5\n1,10,5\n");
  EXPECT_THAT(input_error(run), HasSubstr("episodes.csv:3: episode 1 does not follow episode 1"));
  write_file(run / "episodes.csv", "episode,steps,return\n1,10,nan\n");
  EXPECT_THAT(input_error(run), HasSubstr("episodes.csv:2: column 'return': not a finite number"));
  write_file(run / "episodes.csv", "episode,steps,return\n1,10,5\n2,10\n");
  EXPECT_THAT(input_error(run), HasSubstr("episodes.csv:3: expected 3 fields"));
  write_file(run / "episodes.csv", "");
  EXPECT_THAT(input_error(run), HasSubstr("episodes.csv: empty file"));
}

TEST(RunsInput, OneBadFolderLeavesEarlierOutputsUntouched) {
  ScratchFolder dir;
  auto folders = write_two_presets(dir.path());
  const auto out = dir / "out";
  write_file(out / "groups.csv", "earlier");
  folders.push_back(dir / "missing_run");
  EXPECT_THROW(fa::summarize_runs(folders, into(out)), fa::InputError);
  EXPECT_EQ(read_file(out / "groups.csv"), "earlier");
  EXPECT_FALSE(std::filesystem::exists(out / "runs.csv"));
}

TEST(RunsFigures, DrawsTrainingCurvesRunsAndBoxPlotsAsPngAndSvg) {
  ASSERT_TRUE(fa::gnuplot_available()) << "gnuplot (Debian gnuplot-nox) is a dependency";
  ScratchFolder dir;
  auto folders = write_two_presets(dir.path());
  // A second environment gives a second panel; a run too short to score must not break it.
  folders.push_back(write_run(
      dir.path() / "acrobot", "ngdqn-cg", 1, 120, [](int i) { return -500.0 + i; }, "Acrobot-v1"));
  folders.push_back(write_run(
      dir.path() / "acrobot", "dqn", 1, 50, [](int) { return -500.0; }, "Acrobot-v1"));
  const auto out = dir / "out";
  const auto report = fa::summarize_runs(folders, into(out, true));
  for (const char* stem : {"training_curves", "training_runs", "best100_boxplot"}) {
    for (const char* ext : {".dat", ".gp", ".png", ".svg"}) {
      const auto file = out / (std::string(stem) + ext);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 100u) << file;
    }
    const std::string png = read_file(out / (std::string(stem) + ".png"));
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
    EXPECT_THAT(read_file(out / (std::string(stem) + ".svg")), HasSubstr("<svg"));
  }
  EXPECT_THAT(read_file(out / "best100_boxplot.gp"), HasSubstr("with boxplot"));
  EXPECT_EQ(report.written.size(), 4u + 12u);
}
