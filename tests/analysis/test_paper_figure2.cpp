// The paper's Figure 2 scores as ngdqn.md §7 gives them, and where `analyze runs
// --paper-reference` puts them.
#include "fisherkit/analysis/paper_figure2.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "fisherkit/analysis/gnuplot.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

namespace fa = fisherkit::analysis;
using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::ordered_json;

namespace {

// A run of `episodes` episodes each returning `value`.
std::filesystem::path write_run(const std::filesystem::path& folder, const std::string& env,
                                const std::string& preset, int seed, double value,
                                int episodes = 120) {
  write_file(folder / "config.json", Json{{"preset", preset}, {"env", env}, {"seed", seed}}.dump());
  std::string csv = "episode,steps,return\n";
  for (int i = 1; i <= episodes; ++i)
    csv += std::to_string(i) + ",10," + std::to_string(value) + "\n";
  write_file(folder / "episodes.csv", csv);
  return folder;
}

fa::RunsOptions paper_options(const std::filesystem::path& out, bool figures) {
  fa::RunsOptions o;
  o.out_dir = out;
  o.figures = figures;
  o.paper_reference = true;
  return o;
}

}  // namespace

TEST(PaperFigure2, HasEveryPresetOnEveryEnvironmentOfThePaper) {
  for (const char* env : {"CartPole-v0", "CartPole-v1", "Acrobot-v1", "LunarLander-v2"}) {
    for (const char* preset : {"ngdqn-minresqlp", "ngdqn-cg", "dqn", "dqn-target"}) {
      const auto s = fa::paper_figure2_score(env, preset);
      ASSERT_TRUE(s) << env << " " << preset;
      EXPECT_LE(s->low, s->median) << env << " " << preset;
      EXPECT_LE(s->median, s->high) << env << " " << preset;
      EXPECT_FALSE(s->spread.empty());
    }
  }
  EXPECT_FALSE(fa::paper_figure2_score("MountainCar-v0", "dqn"));
  EXPECT_FALSE(fa::paper_figure2_score("CartPole-v0", "adam"));
}

TEST(PaperFigure2, KeepsTheNotebooksNumbersExactlyAndMarksReadOffOnesApproximate) {
  const auto minres = *fa::paper_figure2_score("Acrobot-v1", "ngdqn-minresqlp");
  EXPECT_EQ(minres.median, -63.19);
  EXPECT_EQ(minres.low, -63.56);
  EXPECT_EQ(minres.high, -62.84);
  EXPECT_FALSE(minres.approximate);
  EXPECT_EQ(fa::paper_score_text(minres), "-63.19 (-63.56 … -62.84)");
  const auto dqn = *fa::paper_figure2_score("LunarLander-v2", "dqn");
  EXPECT_EQ(dqn.median, -34.0);
  EXPECT_EQ(dqn.high, 137.7);
  const auto cg = *fa::paper_figure2_score("Acrobot-v1", "ngdqn-cg");
  EXPECT_TRUE(cg.approximate);
  EXPECT_EQ(fa::paper_score_text(cg), "≈ -63.5");
  EXPECT_EQ(fa::paper_score_text(*fa::paper_figure2_score("LunarLander-v2", "dqn-target")),
            "≈ 233 (≈ 220 … 240)");
}

TEST(PaperFigure2, StandsOnlyBesideTheGroupsThePaperRanAtItsWindow) {
  fa::GroupResult g;
  g.env = "Acrobot-v1";
  g.preset = "dqn";
  EXPECT_TRUE(fa::paper_score_for(g, 100));
  EXPECT_FALSE(fa::paper_score_for(g, 50));  // another score than the paper's
  g.settings = "learning_rate=0.1";
  EXPECT_FALSE(fa::paper_score_for(g, 100));  // another configuration than the paper's
}

TEST(PaperFigure2, AnalyzeRunsSetsItInTheTablesOnlyWhenAsked) {
  ScratchFolder dir;
  const std::vector<std::filesystem::path> folders = {
      write_run(dir / "a1", "Acrobot-v1", "dqn", 1, -90),
      write_run(dir / "a2", "Acrobot-v1", "dqn", 2, -80),
      write_run(dir / "m1", "MountainCar-v0", "dqn", 1, -150)};
  fa::RunsOptions plain;
  plain.out_dir = dir / "plain";
  plain.figures = false;
  fa::summarize_runs(folders, plain);
  EXPECT_THAT(read_file(dir / "plain" / "summary.md"), Not(HasSubstr("paper")));
  EXPECT_THAT(read_file(dir / "plain" / "summary.json"), Not(HasSubstr("\"paper\"")));

  const auto report = fa::summarize_runs(folders, paper_options(dir / "paper", false));
  const std::string md = read_file(dir / "paper" / "summary.md");
  EXPECT_THAT(md, HasSubstr("| paper (ngdqn.md §7) |"));
  EXPECT_THAT(md, HasSubstr("| Acrobot-v1 | dqn | 2 | -85 | -85 |"));
  EXPECT_THAT(md, HasSubstr("| -87.24 (-110.6 … -80.39), min … max of 10 runs"));
  EXPECT_THAT(md, HasSubstr("| MountainCar-v0 | dqn | 1 | -150 | -150 | 0 [-150, -150] | -150 | "
                            "-150 | – |"));
  const auto& groups = report.summary["groups"];
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0]["paper"]["median"], -87.24);
  EXPECT_EQ(groups[0]["paper"]["approximate"], false);
  EXPECT_TRUE(groups[1]["paper"].is_null());
}

TEST(PaperFigure2, NeedsThePapersWindow) {
  ScratchFolder dir;
  auto options = paper_options(dir / "out", false);
  options.window = 50;
  EXPECT_THROW(fa::summarize_runs({write_run(dir / "a1", "Acrobot-v1", "dqn", 1, -90)}, options),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "summary.md"));
}

TEST(PaperFigure2, TheBoxPlotMarksThePapersMedianAndSpread) {
  ASSERT_TRUE(fa::gnuplot_available()) << "gnuplot (Debian gnuplot-nox) is a dependency";
  ScratchFolder dir;
  const std::vector<std::filesystem::path> folders = {
      write_run(dir / "a1", "Acrobot-v1", "dqn", 1, -90),
      write_run(dir / "a2", "Acrobot-v1", "dqn-target", 1, -70),
      write_run(dir / "m1", "MountainCar-v0", "dqn", 1, -150)};
  fa::summarize_runs(folders, paper_options(dir / "out", true));
  const std::string dat = read_file(dir / "out" / "best100_paper.dat");
  EXPECT_THAT(dat, HasSubstr("# index 0: Acrobot-v1 dqn\n-87.2"));
  EXPECT_THAT(dat, HasSubstr("# index 1: Acrobot-v1 dqn-target\n-66 -68 -65\n"));
  EXPECT_THAT(dat, HasSubstr("# index 2: MountainCar-v0 dqn\nNaN NaN NaN\n"));
  const std::string gp = read_file(dir / "out" / "best100_boxplot.gp");
  EXPECT_THAT(gp, HasSubstr("'best100_paper.dat' index 0 using (1-0.33):1:2:3 with yerrorbars"));
  EXPECT_THAT(gp, HasSubstr("'best100_paper.dat' index 1 using (2-0.33):1:2:3 with yerrorbars"));
  EXPECT_THAT(gp, Not(HasSubstr("'best100_paper.dat' index 2")));  // the paper has no MountainCar
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "best100_boxplot.png"));
  EXPECT_THAT(read_file(dir / "out" / "training_curves.gp"), HasSubstr("\"dqn (1 run)\""));

  fa::RunsOptions plain;
  plain.out_dir = dir / "plain";
  fa::summarize_runs(folders, plain);
  EXPECT_FALSE(std::filesystem::exists(dir / "plain" / "best100_paper.dat"));
  EXPECT_THAT(read_file(dir / "plain" / "best100_boxplot.gp"), Not(HasSubstr("best100_paper")));
}
