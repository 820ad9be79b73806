// `analyze runs` on a sweep folder: every run folder under it, found in natural order, and
// grouped by everything that varies besides the seed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

namespace fa = fisherkit::analysis;
namespace fs = std::filesystem;
using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::ordered_json;

namespace {

// A run folder of `episodes` episodes returning `ret` each, with these config fields.
fs::path write_run(const fs::path& folder, Json config, int episodes, double ret) {
  write_file(folder / "config.json", config.dump());
  std::string csv = "episode,steps,return\n";
  for (int i = 0; i < episodes; ++i) csv += std::to_string(i) + ",10," + std::to_string(ret) + "\n";
  write_file(folder / "episodes.csv", csv);
  return folder;
}

Json config(const std::string& preset, int seed, double lr) {
  return {{"preset", preset},
          {"env", "CartPole-v0"},
          {"seed", seed},
          {"learning_rate", lr},
          {"hidden_layers", {64, 64}}};
}

}  // namespace

TEST(RunsSweepFolder, FindsEveryRunFolderUnderASweepInNaturalOrder) {
  ScratchFolder dir;
  const auto runs = dir / "sw" / "runs";
  for (int seed : {10, 2, 1})
    write_run(runs / ("cg__seed-" + std::to_string(seed)), config("ngdqn-cg", seed, 0.1), 3, 1);
  write_run(runs / "cg__seed-1" / "nested", config("ngdqn-cg", 9, 0.1), 3, 1);  // inside a run
  write_file(runs / "not-started" / "config.json", "{}");                       // no episodes yet
  write_run(runs / ".hidden", config("ngdqn-cg", 7, 0.1), 3, 1);
  write_file(dir / "sw" / "analysis" / "summary.json", "{}");
  write_file(runs / "empty" / "config.json", "{}");
  write_file(runs / "empty" / "episodes.csv", "episode,steps,return\n");

  const auto found = fa::find_run_folders(dir / "sw");
  EXPECT_THAT(found, ElementsAre(runs / "cg__seed-1", runs / "cg__seed-2", runs / "cg__seed-10"));
  EXPECT_THAT(fa::find_run_folders(runs / "cg__seed-2"), ElementsAre(runs / "cg__seed-2"));

  const auto expanded = fa::expand_run_folders({runs / "cg__seed-10", dir / "sw"});
  EXPECT_EQ(expanded.size(), 4u);
  EXPECT_EQ(expanded.front(), runs / "cg__seed-10");
  try {
    fa::expand_run_folders({dir / "sw" / "analysis"});
    FAIL() << "no InputError";
  } catch (const fa::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("neither a run folder (no config.json) nor a folder holding "
                                    "run folders"));
  }
}

TEST(RunsSweepFolder, GroupsByEverythingThatVariesBesidesTheSeed) {
  ScratchFolder dir;
  std::vector<fs::path> folders;
  for (int seed : {1, 2}) {
    folders.push_back(write_run(dir / ("cg_lr0.1_" + std::to_string(seed)),
                                config("ngdqn-cg", seed, 0.1), 100, 10 + seed));
    folders.push_back(write_run(dir / ("cg_lr1_" + std::to_string(seed)),
                                config("ngdqn-cg", seed, 1.0), 100, 20 + seed));
    // dqn: only seeds differ, so no settings.
    folders.push_back(
        write_run(dir / ("dqn_" + std::to_string(seed)), config("dqn", seed, 0.5), 100, 30));
  }
  auto big = config("dqn", 3, 0.5);
  big["hidden_layers"] = {256, 128};
  folders.push_back(write_run(dir / "dqn_big", big, 100, 40));

  fa::RunsOptions options;
  options.out_dir = dir / "out";
  options.figures = false;
  const auto report = fa::summarize_runs(folders, options);
  const auto& g = report.analysis.groups;
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].preset, "ngdqn-cg");
  EXPECT_EQ(g[0].settings, "learning_rate=0.1");
  EXPECT_EQ(g[0].runs, 2u);
  EXPECT_DOUBLE_EQ(g[0].best_average.median, 11.5);
  EXPECT_EQ(g[1].settings, "learning_rate=1");
  EXPECT_EQ(g[1].label(), "ngdqn-cg learning_rate=1");
  EXPECT_EQ(g[2].preset, "dqn");
  EXPECT_EQ(g[2].settings, "hidden_layers=256x128");
  EXPECT_EQ(g[3].settings, "hidden_layers=64x64");
  EXPECT_EQ(g[3].runs, 2u);
  EXPECT_EQ(report.analysis.runs[0].settings, "learning_rate=0.1");

  const auto csv = read_file(dir / "out" / "groups.csv");
  EXPECT_THAT(csv,
              HasSubstr("env,preset,runs,scored_runs,mean,median,q1,q3,iqr,min,max,settings\n"));
  EXPECT_THAT(
      csv,
      HasSubstr("CartPole-v0,ngdqn-cg,2,2,11.5,11.5,11.25,11.75,0.5,11,12,learning_rate=0.1\n"));
  EXPECT_THAT(read_file(dir / "out" / "summary.md"),
              HasSubstr("| CartPole-v0 | ngdqn-cg | learning_rate=1 | 2 |"));
  const auto summary = Json::parse(read_file(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["groups"][3]["settings"], "hidden_layers=64x64");
  // runs.csv stays plain CSV: no commas in the settings.
  EXPECT_THAT(read_file(dir / "out" / "runs.csv"), HasSubstr(",hidden_layers=256x128\n"));
}

TEST(RunsSweepFolder, RunsThatDifferOnlyBySeedKeepTheFormerTables) {
  ScratchFolder dir;
  std::vector<fs::path> folders;
  for (int seed : {1, 2})
    folders.push_back(write_run(dir / std::to_string(seed), config("dqn", seed, 0.5), 100, seed));
  fa::RunsOptions options;
  options.out_dir = dir / "out";
  options.figures = false;
  fa::summarize_runs(folders, options);
  EXPECT_THAT(read_file(dir / "out" / "summary.md"),
              AllOf(HasSubstr("| Env | Preset | runs | mean |"), Not(HasSubstr("Settings"))));
  EXPECT_THAT(read_file(dir / "out" / "groups.csv"), HasSubstr(",1,2,\n"));
}
