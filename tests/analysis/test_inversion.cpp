#include "fisherkit/analysis/inversion.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/gnuplot.hpp"
#include "fisherkit/analysis/statistics.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

namespace fa = fisherkit::analysis;
using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

namespace {

const char* kPerUpdateHeader =
    "update,episode,method,step_norm,angle_to_exact,relative_residual,iterations,"
    "operator_applications,seconds\n";
const char* kEigenHeader =
    "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,lambda_max_paper,"
    "power_operator_applications,lanczos_operator_applications,paper_operator_applications,"
    "exact_step_norm\n";

// Four updates with hand-picked values (see the expectations below for what each implies).
void write_study(const std::filesystem::path& dir) {
  std::string per_update = kPerUpdateHeader;
  const double gj_seconds[] = {0.04, 0.02, 0.03, 0.05};  // median 0.035
  for (int u = 0; u < 4; ++u) {
    const double exact = u + 1.0;
    const auto row = [&](const std::string& method, double norm, double angle, double seconds,
                         int iterations) {
      per_update += std::to_string(u) + "," + std::to_string(u / 2) + "," + method + "," +
                    std::to_string(norm) + "," + std::to_string(angle) + ",1e-5," +
                    std::to_string(iterations) + "," + std::to_string(iterations) + "," +
                    std::to_string(seconds) + "\n";
    };
    row("gauss-jordan", exact, 0.0, gj_seconds[u], 1);
    row("cg", 0.9 * exact, 0.01 * (u + 1), 0.001 * (u + 1), 10 + u);
    row("mystery", exact, 1e-9, 0.07, 1);
  }
  write_file(dir / "per_update.csv", per_update);
  std::string eigen = kEigenHeader;
  const double lambda[] = {60, 100, 120, 40};  // damping 6: ratios 0.1, 0.06, 0.05, 0.15
  const double power_factor[] = {1.005, 1.005, 1.005, 1.02};
  const double paper[] = {60 * 0.995, 100 * 0.995, 0.0, 40 * 0.995};
  for (int u = 0; u < 4; ++u) {
    char line[512];
    std::snprintf(line, sizeof line, "%d,6,%.17g,%.17g,%.17g,%.17g,%d,30,5000,%d\n", u, lambda[u],
                  lambda[u] * power_factor[u], lambda[u], paper[u], 10 * (u + 1), u + 1);
    eigen += line;
  }
  write_file(dir / "eigen.csv", eigen);
  write_file(dir / "run.json",
             R"({"env": "CartPole-v0", "stepper": "cg", "seed": 7, "machine": {"cpu": "test cpu"},
                 "reference_step": "eigendecomposition"})");
}

fa::InversionOptions tables_only(const std::filesystem::path& out = {}) {
  fa::InversionOptions options;
  options.out_dir = out;
  options.figures = false;
  return options;
}

std::string input_error(const std::filesystem::path& dir) {
  try {
    fa::read_inversion(dir);
  } catch (const fa::InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace

TEST(InversionSummary, OrdersMethodsAsThePaperAndAppendsUnknownOnes) {
  ScratchFolder dir;
  write_study(dir.path());
  const auto data = fa::read_inversion(dir.path());
  EXPECT_EQ(data.methods(), (std::vector<std::string>{"cg", "gauss-jordan", "mystery"}));
  EXPECT_EQ(data.per_update.size(), 12u);
  EXPECT_EQ(data.eigen.size(), 4u);
}

TEST(InversionSummary, GivesMediansQuartilesAndRatiosToGaussJordanAndTheExactStep) {
  ScratchFolder dir;
  write_study(dir.path());
  const Json s = fa::inversion_summary(fa::read_inversion(dir.path()));
  const auto& cg = s["methods"]["cg"];
  EXPECT_EQ(cg["updates"], 4);
  EXPECT_NEAR(cg["angle_to_exact"]["median"].get<double>(), 0.025, 1e-12);
  EXPECT_NEAR(cg["angle_to_exact"]["q1"].get<double>(), 0.0175, 1e-12);
  EXPECT_NEAR(cg["angle_to_exact"]["q3"].get<double>(), 0.0325, 1e-12);
  EXPECT_NEAR(cg["angle_to_exact"]["iqr"].get<double>(), 0.015, 1e-12);
  EXPECT_NEAR(cg["iterations"]["median"].get<double>(), 11.5, 1e-12);
  EXPECT_NEAR(cg["step_norm_ratio_to_exact"]["median"].get<double>(), 0.9, 1e-12);
  EXPECT_NEAR(cg["seconds"]["median"].get<double>(), 0.0025, 1e-12);
  // CG's median time 0.0025 s over Gauss-Jordan's 0.035 s.
  EXPECT_NEAR(cg["median_seconds_ratio_to_gauss_jordan"].get<double>(), 0.0025 / 0.035, 1e-12);
  EXPECT_NEAR(cg["speedup_over_gauss_jordan"].get<double>(), 14.0, 1e-9);
  // Per update: 0.001/0.04, 0.002/0.02, 0.003/0.03, 0.004/0.05 -> median of .025,.1,.1,.08.
  EXPECT_NEAR(cg["per_update_seconds_ratio_to_gauss_jordan"]["median"].get<double>(), 0.09, 1e-12);
  EXPECT_NEAR(s["methods"]["gauss-jordan"]["median_seconds_ratio_to_gauss_jordan"].get<double>(),
              1.0, 1e-15);
  EXPECT_NEAR(s["methods"]["mystery"]["speedup_over_gauss_jordan"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(s["methods"]["gauss-jordan"]["step_norm_ratio_to_exact"]["max"].get<double>(), 1.0,
              1e-12);
  EXPECT_EQ(s["quantile_definition"], fa::kQuantileDefinition);
}

TEST(InversionSummary, GivesDampingOverLambdaMaxAndTheShareOfUpdatesInFiveToTenPercent) {
  ScratchFolder dir;
  write_study(dir.path());
  const Json s = fa::inversion_summary(fa::read_inversion(dir.path()));
  const auto& r = s["damping_over_lambda_max"];
  // 6/60, 6/100, 6/120, 6/40 = 0.1, 0.06, 0.05, 0.15: both ends of [5 %, 10 %] count.
  EXPECT_NEAR(r["median"].get<double>(), 0.08, 1e-12);
  EXPECT_NEAR(r["q1"].get<double>(), 0.0575, 1e-12);
  EXPECT_NEAR(r["q3"].get<double>(), 0.1125, 1e-12);
  EXPECT_DOUBLE_EQ(r["fraction_in_5_to_10_percent"].get<double>(), 0.75);
  EXPECT_NEAR(s["lambda_max_exact"]["median"].get<double>(), 80.0, 1e-12);
  EXPECT_NEAR(s["damping"]["median"].get<double>(), 6.0, 1e-12);
}

TEST(InversionSummary, GivesEachLambdaMaxEstimatorsRelativeErrorAndCost) {
  ScratchFolder dir;
  write_study(dir.path());
  const Json s = fa::inversion_summary(fa::read_inversion(dir.path()));
  const auto& power = s["lambda_max_estimators"]["power"];
  EXPECT_NEAR(power["relative_error"]["median"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(power["relative_error"]["max"].get<double>(), 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(power["fraction_within_1e-2"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(power["fraction_within_1e-6"].get<double>(), 0.0);
  EXPECT_NEAR(power["operator_applications"]["median"].get<double>(), 25.0, 1e-12);
  const auto& lanczos = s["lambda_max_estimators"]["lanczos"];
  EXPECT_DOUBLE_EQ(lanczos["relative_error"]["max"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(lanczos["fraction_within_1e-6"].get<double>(), 1.0);
  const auto& paper = s["lambda_max_estimators"]["paper"];
  EXPECT_NEAR(paper["relative_error"]["max"].get<double>(), 1.0, 1e-12);  // the failed ascent
  EXPECT_DOUBLE_EQ(paper["fraction_within_1e-2"].get<double>(), 0.75);
}

TEST(InversionSummary, CarriesRunJsonThroughIntoJsonAndMarkdown) {
  ScratchFolder dir;
  write_study(dir.path());
  const auto report = fa::summarize_inversion(dir.path(), tables_only());
  EXPECT_EQ(report.summary["run"]["machine"]["cpu"], "test cpu");
  EXPECT_EQ(report.summary["run"]["seed"], 7);
  const Json on_disk = Json::parse(read_file(dir / "summary.json"));
  EXPECT_EQ(on_disk, report.summary);
  const std::string md = read_file(dir / "summary.md");
  EXPECT_EQ(md, report.markdown);
  EXPECT_THAT(md, HasSubstr("- `machine.cpu`: test cpu"));
  EXPECT_THAT(md, HasSubstr("Exact step: eigendecomposition."));
  EXPECT_EQ(report.summary["reference_step"], "eigendecomposition");
  EXPECT_THAT(md,
              HasSubstr("| cg | 2.25 [1.575, 2.925] | 0.9 [0.9, 0.9] | 0.025 [0.0175, 0.0325]"));
  EXPECT_THAT(md, HasSubstr("(14× faster)"));
  EXPECT_THAT(md, HasSubstr("| 2 (2× slower) |"));
  EXPECT_THAT(md, HasSubstr("[5 %, 10 %] on 75 % of the updates"));
  EXPECT_THAT(md, HasSubstr("Hyndman & Fan type 7"));
}

// A folder from before the cross-check columns and the plan reads as it did: no cross-check
// summary, nothing listed as not run.
TEST(InversionSummary, AFolderWithoutTheCrossCheckColumnsHasNoCrossCheckSummary) {
  ScratchFolder dir;
  write_study(dir.path());
  const auto data = fa::read_inversion(dir.path());
  EXPECT_FALSE(data.has_cross_check);
  EXPECT_TRUE(std::isnan(data.per_update.front().angle_to_cross_check));
  const Json s = fa::inversion_summary(data);
  EXPECT_FALSE(s.contains("reference_cross_check"));
  EXPECT_FALSE(s.contains("method_schedule"));
  EXPECT_FALSE(s["methods"]["cg"].contains("angle_to_cross_check"));
  const std::string md = fa::inversion_markdown(s);
  EXPECT_THAT(md, ::testing::Not(HasSubstr("Not run at every compared update")));
  EXPECT_THAT(md, ::testing::Not(HasSubstr("Cross-check")));
}

// bench_inversion's cross-check columns (nan where it did not run) and its plan in run.json.
TEST(InversionSummary, SummarisesTheCrossCheckAndListsWhatDidNotRunWithItsReason) {
  ScratchFolder dir;
  write_study(dir.path());
  std::string per_update = read_file(dir / "per_update.csv");
  std::string with_angle;
  std::istringstream lines(per_update);
  int row = 0;
  for (std::string line; std::getline(lines, line); ++row) {
    with_angle += line + (row == 0 ? ",angle_to_cross_check" : row % 2 ? ",1e-15" : ",nan") + "\n";
  }
  write_file(dir / "per_update.csv", with_angle);
  std::string eigen;
  std::istringstream eigen_lines(read_file(dir / "eigen.csv"));
  // Updates 0 and 2 cross-checked (λmax 60 and 120 against 60 (1 + 1e-12) and 120), 1 and 3 not.
  const char* extra[] = {",lambda_max_cross_check,cross_check_step_difference",
                         ",60.00000000006,2e-14", ",nan,nan", ",120,4e-14", ",nan,nan"};
  row = 0;
  for (std::string line; std::getline(eigen_lines, line); ++row) eigen += line + extra[row] + "\n";
  write_file(dir / "eigen.csv", eigen);
  write_file(dir / "run.json", R"({"env": "Acrobot-v1",
      "method_schedule": {"cg": {"schedule": "every compared update", "every": 1, "reason": ""},
                          "gauss-jordan": {"schedule": "every 2nd compared update", "every": 2,
                                           "reason": "p = 4,803 is over 2,000 parameters"},
                          "cholmod": {"schedule": "skipped", "every": 0,
                                      "reason": "too big for the test"}},
      "cross_check": {"enabled": true, "schedule": "every 2nd compared update", "every": 2,
                      "reason": "with the exact p x p methods"}})");

  const auto data = fa::read_inversion(dir.path());
  EXPECT_TRUE(data.has_cross_check);
  const auto report = fa::summarize_inversion(dir.path(), tables_only());
  const Json& cc = report.summary["reference_cross_check"];
  EXPECT_EQ(cc["updates_checked"], 2);
  EXPECT_NEAR(cc["step_difference"]["max"].get<double>(), 4e-14, 1e-28);
  EXPECT_NEAR(cc["lambda_max_relative_difference"]["max"].get<double>(), 1e-12, 1e-15);
  EXPECT_EQ(report.summary["methods"]["cg"]["angle_to_cross_check"]["count"], 2);
  EXPECT_EQ(report.summary["methods"]["cg"]["angle_to_cross_check"]["non_finite"], 2);
  EXPECT_EQ(report.summary["method_schedule"]["cholmod"]["every"], 0);
  EXPECT_EQ(report.summary["cross_check"]["every"], 2);
  const std::string& md = report.markdown;
  EXPECT_THAT(md,
              HasSubstr("Not run at every compared update:\n\n"
                        "- `gauss-jordan`: every 2nd compared update — p = 4,803 is over 2,000 "
                        "parameters\n"
                        "- `cholmod`: skipped — too big for the test\n"
                        "- the p × p cross-check of the exact step: every 2nd compared update — "
                        "with the exact p x p methods\n"));
  EXPECT_THAT(md, ::testing::Not(HasSubstr("- `cg`:")));
  EXPECT_THAT(md, HasSubstr("p × p eigendecomposition of F on 2 updates: relative step difference "
                            "median 3e-14, max 4e-14"));
  // The plan has its own section, not lines in the settings list.
  EXPECT_THAT(md, ::testing::Not(HasSubstr("`method_schedule.")));
}

TEST(InversionSummary, ASkippedCrossCheckIsSaidWithItsReason) {
  ScratchFolder dir;
  write_study(dir.path());
  write_file(dir / "run.json", R"({"cross_check": {"enabled": false, "schedule": "skipped",
      "every": 0, "reason": "p = 35,716 is over the cross-check limit of 2,000 parameters"}})");
  const auto report = fa::summarize_inversion(dir.path(), tables_only());
  EXPECT_THAT(report.markdown,
              HasSubstr("No p × p cross-check of the exact step: p = 35,716 is over the "
                        "cross-check limit of 2,000 parameters.\n"));
}

TEST(InversionSummary, WithoutRunJsonTheRunIsNull) {
  ScratchFolder dir;
  write_study(dir.path());
  std::filesystem::remove(dir / "run.json");
  const Json s = fa::inversion_summary(fa::read_inversion(dir.path()));
  EXPECT_TRUE(s["run"].is_null());
}

TEST(InversionSummary, WritesIntoAnotherFolderWhenAsked) {
  ScratchFolder dir;
  write_study(dir.path());
  const auto out = dir / "elsewhere";
  fa::summarize_inversion(dir.path(), tables_only(out));
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "summary.md"));
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
}

TEST(InversionInput, NamesTheMissingFileOrColumnOrBadValue) {
  ScratchFolder dir;
  EXPECT_THAT(input_error(dir / "absent"), HasSubstr("absent: not a folder"));
  EXPECT_THAT(input_error(dir.path()), HasSubstr("per_update.csv: no such file"));
  write_study(dir.path());
  std::filesystem::remove(dir / "eigen.csv");
  EXPECT_THAT(input_error(dir.path()), HasSubstr("eigen.csv: no such file"));
  write_study(dir.path());
  write_file(dir / "eigen.csv", "update,damping\n0,6\n");
  EXPECT_THAT(input_error(dir.path()), HasSubstr("eigen.csv: missing column 'lambda_max_exact'"));
  write_study(dir.path());
  auto text = read_file(dir / "per_update.csv");
  text.replace(text.find("gauss-jordan,1.0"), 16, "gauss-jordan,one");
  write_file(dir / "per_update.csv", text);
  EXPECT_THAT(input_error(dir.path()), HasSubstr("per_update.csv:2: column 'step_norm': 'one"));
  write_study(dir.path());
  write_file(dir / "per_update.csv", std::string(kPerUpdateHeader) + "0,0,,1,0,0,1,1,0.1\n");
  EXPECT_THAT(input_error(dir.path()), HasSubstr("per_update.csv:2: column 'method': empty field"));
  write_study(dir.path());
  write_file(dir / "eigen.csv",
             std::string(kEigenHeader) + "0,6,1,1,1,1,1,1,1,1\n0,6,1,1,1,1,1,1,1,1\n");
  EXPECT_THAT(input_error(dir.path()),
              HasSubstr("eigen.csv:3: update 0 at damping 6 already given on line 2"));
  write_study(dir.path());
  write_file(dir / "eigen.csv", std::string(kEigenHeader) + "0,nan,1,1,1,1,1,1,1,1\n");
  EXPECT_THAT(input_error(dir.path()),
              HasSubstr("eigen.csv:2: column 'damping': must be finite and > 0"));
  write_study(dir.path());
  write_file(dir / "run.json", "{\"env\": ");
  EXPECT_THAT(input_error(dir.path()), HasSubstr("run.json: not valid JSON"));
}

TEST(InversionInput, BadInputLeavesAnEarlierSummaryUntouched) {
  ScratchFolder dir;
  write_study(dir.path());
  write_file(dir / "summary.json", "earlier");
  write_file(dir / "summary.md", "earlier");
  write_file(dir / "eigen.csv", std::string(kEigenHeader) + "0,6,1,1\n");
  EXPECT_THROW(fa::summarize_inversion(dir.path(), tables_only()), fa::InputError);
  EXPECT_EQ(read_file(dir / "summary.json"), "earlier");
  EXPECT_EQ(read_file(dir / "summary.md"), "earlier");
}

TEST(InversionFigures, DrawsPngAndSvgWithTheirDataAndScripts) {
  ASSERT_TRUE(fa::gnuplot_available()) << "gnuplot (Debian gnuplot-nox) is a dependency";
  ScratchFolder dir;
  write_study(dir.path());
  const auto report = fa::summarize_inversion(dir.path());
  for (const char* stem : {"inversion", "lambda_max_estimators"}) {
    for (const char* ext : {".dat", ".gp", ".png", ".svg"}) {
      const auto file = dir / (std::string(stem) + ext);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 100u) << file;
      EXPECT_NE(std::find(report.written.begin(), report.written.end(), file), report.written.end())
          << file;
    }
    const std::string png = read_file(dir / (std::string(stem) + ".png"));
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
    EXPECT_THAT(read_file(dir / (std::string(stem) + ".svg")), HasSubstr("<svg"));
  }
  // The data file's header names the columns the script plots.
  const std::string dat = read_file(dir / "inversion.dat");
  EXPECT_THAT(dat.substr(0, dat.find('\n')), HasSubstr("cg_angle_ma"));
  EXPECT_THAT(read_file(dir / "inversion.gp"), HasSubstr("\"cg_angle_ma\""));
}

// The hand-picked study of write_study, recorded as a paper-regime run.
void write_paper_regime_study(const std::filesystem::path& dir) {
  write_study(dir);
  write_file(dir / "run.json",
             R"({"env": "CartPole-v0", "stepper": "cg", "regime": "paper", "init": "normal",
                 "maxit": 4})");
}

const Json& paper_row(const Json& summary, const std::string& quantity) {
  for (const Json& r : summary["paper_figure3"]["rows"])
    if (r["quantity"] == quantity) return r;
  throw std::runtime_error("no row " + quantity);
}

TEST(InversionPaperRegime, OnlyAPaperRegimeRunGetsTheFigure3Table) {
  ScratchFolder plain("inversion_plain"), paper("inversion_paper");
  write_study(plain.path());
  write_paper_regime_study(paper.path());
  EXPECT_FALSE(
      fa::summarize_inversion(plain.path(), tables_only()).summary.contains("paper_figure3"));
  const auto report = fa::summarize_inversion(paper.path(), tables_only());
  ASSERT_TRUE(report.summary.contains("paper_figure3"));
  EXPECT_THAT(report.markdown, HasSubstr("### Against the paper's Figure 3"));
  EXPECT_THAT(read_file(paper / "summary.md"), HasSubstr("| median λmax | 80 | [60, 100] | yes |"));
}

TEST(InversionPaperRegime, TabulatesThePapersBandsAgainstOurValuesAndMovingAverages) {
  ScratchFolder dir;
  write_paper_regime_study(dir.path());
  const Json s = fa::summarize_inversion(dir.path(), tables_only()).summary;
  const Json& lambda = paper_row(s, "lambda_max");
  EXPECT_EQ(lambda["paper"], Json::array({68.0, 92.0}));
  EXPECT_DOUBLE_EQ(lambda["ours"]["median"].get<double>(), 80.0);  // of 60, 100, 120, 40
  // The 100-update moving average over the first updates: 60, 80, 93.3, 80; half in [68, 92].
  EXPECT_DOUBLE_EQ(lambda["ours_moving_average"]["min"].get<double>(), 60.0);
  EXPECT_NEAR(lambda["ours_moving_average"]["max"].get<double>(), 280.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(lambda["moving_average_fraction_in_paper_band"].get<double>(), 0.5);
  const Json& angle = paper_row(s, "angle.cg");
  EXPECT_NEAR(angle["ours"]["median"].get<double>(), 0.025, 1e-12);
  EXPECT_DOUBLE_EQ(angle["moving_average_fraction_in_paper_band"].get<double>(), 0.0);
  EXPECT_NEAR(paper_row(s, "step_norm_ratio.cg")["ours"]["median"].get<double>(), 0.9, 1e-6);
  EXPECT_NEAR(paper_row(s, "seconds.cg")["ours"]["median"].get<double>(), 0.0025, 1e-12);
  EXPECT_NEAR(paper_row(s, "seconds.gauss-jordan")["ours"]["median"].get<double>(), 0.035, 1e-12);
  // No MINRES-QLP rows in this folder: its rows are there, with nothing in them.
  EXPECT_EQ(paper_row(s, "angle.minres-qlp")["ours"]["count"], 0);
  EXPECT_TRUE(paper_row(s, "angle.minres-qlp")["ours"]["median"].is_null());
}

TEST(InversionPaperRegime, ReportsIssue12sChecksAsValuesAgainstTargets) {
  ScratchFolder dir;
  write_paper_regime_study(dir.path());
  const Json checks =
      fa::summarize_inversion(dir.path(), tables_only()).summary["paper_figure3"]["checks"];
  ASSERT_EQ(checks.size(), 4u);
  EXPECT_EQ(checks[0]["check"], "median λmax");
  EXPECT_DOUBLE_EQ(checks[0]["value"].get<double>(), 80.0);
  EXPECT_EQ(checks[0]["within"], true);
  EXPECT_DOUBLE_EQ(checks[1]["value"].get<double>(), 0.75);  // 0.1, 0.06 and 0.05 of 4
  EXPECT_EQ(checks[1]["within"], true);
  EXPECT_NEAR(checks[2]["value"].get<double>(), 0.025, 1e-12);  // cg: below 0.03
  EXPECT_EQ(checks[2]["within"], false);
  EXPECT_TRUE(checks[3]["value"].is_null());  // no MINRES-QLP
  EXPECT_TRUE(checks[3]["within"].is_null());
}

TEST(InversionPaperRegime, TheFigureShadesThePapersBandsAndAddsTheNormRatio) {
  ASSERT_TRUE(fa::gnuplot_available()) << "gnuplot (Debian gnuplot-nox) is a dependency";
  ScratchFolder plain("inversion_plain"), paper("inversion_paper");
  write_study(plain.path());
  write_paper_regime_study(paper.path());
  fa::summarize_inversion(plain.path());
  fa::summarize_inversion(paper.path());
  const std::string gp = read_file(paper / "inversion.gp");
  EXPECT_THAT(gp, HasSubstr("layout 3,2"));
  EXPECT_THAT(gp, HasSubstr(":(0.04):(0.075) with filledcurves"));
  EXPECT_THAT(gp, HasSubstr(":(68):(92) with filledcurves"));
  EXPECT_THAT(gp, HasSubstr("\"cg_norm_ratio_ma\""));
  EXPECT_THAT(gp, HasSubstr("\"damping_over_lambda_max_ma\""));
  const std::string dat = read_file(paper / "inversion.dat");
  EXPECT_THAT(dat.substr(0, dat.find('\n')), HasSubstr("cg_norm_ratio_ma"));
  EXPECT_EQ(read_file(paper / "inversion.png").substr(0, 4), std::string("\x89PNG", 4));
  EXPECT_THAT(read_file(plain / "inversion.gp"), ::testing::Not(HasSubstr("filledcurves")));
  EXPECT_THAT(read_file(plain / "inversion.gp"), HasSubstr("layout 2,2"));
}

TEST(InversionFigures, AMissingGnuplotIsAPlotErrorAndTheTablesAreKept) {
  ScratchFolder dir;
  write_study(dir.path());
  fa::InversionOptions options;
  options.gnuplot.executable = (dir / "no-such-gnuplot").string();
  try {
    fa::summarize_inversion(dir.path(), options);
    FAIL() << "no PlotError";
  } catch (const fa::PlotError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot run"));
    EXPECT_THAT(e.what(), HasSubstr("inversion.gp"));
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.md"));
}

TEST(InversionFigures, AFailingGnuplotIsAPlotErrorWithItsStatus) {
  ScratchFolder dir;
  write_study(dir.path());
  fa::InversionOptions options;
  options.gnuplot.executable = "false";
  try {
    fa::summarize_inversion(dir.path(), options);
    FAIL() << "no PlotError";
  } catch (const fa::PlotError& e) {
    EXPECT_THAT(e.what(), HasSubstr("exited with status 1"));
  }
}

namespace {

// Three updates of a settings study: cg under rtol 1e-2 and 1e-6 at d = 6 and 60 (s0..s3), and
// gauss-jordan once per damping under its first setting (s0, s2), rtol and maxit nan.
void write_settings_study(const std::filesystem::path& dir) {
  std::string per_update = std::string(kPerUpdateHeader);
  per_update.pop_back();
  per_update += ",angle_to_cross_check,setting,rtol,maxit,damping\n";
  std::string eigen = std::string(kEigenHeader);
  const double lambda[] = {60, 100, 120};
  for (int u = 0; u < 3; ++u) {
    const auto row = [&](const char* method, double norm, double angle, int its, double seconds,
                         const char* setting, const char* rtol, const char* maxit, double d) {
      char line[512];
      std::snprintf(line, sizeof line, "%d,0,%s,%.17g,%.17g,1e-5,%d,%d,%.17g,nan,%s,%s,%s,%g\n", u,
                    method, norm, angle, its, its, seconds, setting, rtol, maxit, d);
      per_update += line;
    };
    for (double d : {6.0, 60.0}) {
      const double exact = 1.0 / d;
      const bool first = d == 6.0;
      row("gauss-jordan", exact, 0.0, 1, 0.03, first ? "s0" : "s2", "nan", "nan", d);
      row("cg", 0.5 * exact, 0.1, 2 + u, 1e-4, first ? "s0" : "s2", "0.01", "50", d);
      row("cg", exact, 1e-7, 10 + u, 5e-4, first ? "s1" : "s3", "1e-06", "50", d);
      char line[256];
      std::snprintf(line, sizeof line, "%d,%g,%g,%g,%g,%g,10,30,5000,%.17g\n", u, d, lambda[u],
                    lambda[u], lambda[u], lambda[u], exact);
      eigen += line;
    }
  }
  write_file(dir / "per_update.csv", per_update);
  write_file(dir / "eigen.csv", eigen);
}

}  // namespace

TEST(InversionSettings, SummarisesEveryMetricPerMethodAndSetting) {
  ScratchFolder dir;
  write_settings_study(dir.path());
  const auto data = fa::read_inversion(dir.path());
  const auto settings = data.settings();
  ASSERT_EQ(settings.size(), 4u);
  EXPECT_EQ(settings[1].label, "s1");
  EXPECT_EQ(settings[1].rtol, 1e-6);
  EXPECT_EQ(settings[1].maxit, 50);
  EXPECT_EQ(settings[2].damping, 60);
  EXPECT_EQ(data.dampings(), (std::vector<double>{6, 60}));
  const auto gj = std::find_if(data.per_update.begin(), data.per_update.end(),
                               [](const fa::UpdateRow& r) { return r.method == "gauss-jordan"; });
  EXPECT_TRUE(std::isnan(gj->rtol));
  EXPECT_TRUE(std::isnan(gj->maxit));

  const Json s = fa::summarize_inversion(dir.path(), tables_only()).summary;
  EXPECT_EQ(s["source"]["updates"], 3);
  // "methods" is the first setting's: cg at rtol 1e-2, d = 6, half the exact step.
  EXPECT_NEAR(s["methods"]["cg"]["step_norm_ratio_to_exact"]["median"].get<double>(), 0.5, 1e-12);
  ASSERT_EQ(s["settings"].size(), 4u);
  EXPECT_EQ(s["settings"][3]["setting"], "s3");
  EXPECT_EQ(s["settings"][3]["rtol"], 1e-6);
  EXPECT_NEAR(s["settings"][3]["damping_over_lambda_max"]["median"].get<double>(), 0.6, 1e-12);
  // Every setting has cg; gauss-jordan only the first of each damping.
  for (const char* label : {"s0", "s1", "s2", "s3"})
    EXPECT_TRUE(s["by_setting"][label].contains("cg"));
  EXPECT_TRUE(s["by_setting"]["s2"].contains("gauss-jordan"));
  EXPECT_FALSE(s["by_setting"]["s3"].contains("gauss-jordan"));
  // Ratios pair rows of the same update and damping.
  EXPECT_NEAR(s["by_setting"]["s3"]["cg"]["step_norm_ratio_to_exact"]["median"].get<double>(), 1.0,
              1e-12);
  EXPECT_NEAR(s["by_setting"]["s3"]["cg"]["iterations"]["median"].get<double>(), 11, 1e-12);
  EXPECT_NEAR(s["by_setting"]["s1"]["cg"]["per_update_seconds_ratio_to_gauss_jordan"]["median"]
                  .get<double>(),
              5e-4 / 0.03, 1e-12);
  ASSERT_EQ(s["by_damping"].size(), 2u);
  EXPECT_NEAR(s["by_damping"][1]["exact_step_norm"]["median"].get<double>(), 1.0 / 60, 1e-12);
  // The eigenvalue summaries are the first damping's, not every row's.
  EXPECT_NEAR(s["damping"]["max"].get<double>(), 6, 1e-12);
  const std::string md = read_file(dir / "summary.md");
  EXPECT_THAT(md, HasSubstr("### Per setting"));
  EXPECT_THAT(md, HasSubstr("| s3 | cg |"));
}

// Settings sort by their number (s2 before s10); any other label, a number too long to read
// among them (a hand-made or corrupt file; the fuzzer found one), after them as it came.
TEST(InversionSettings, OrdersSettingsByNumberAndOtherLabelsAfterThem) {
  ScratchFolder dir;
  std::string per_update = std::string(kPerUpdateHeader);
  per_update.pop_back();
  per_update += ",angle_to_cross_check,setting,rtol,maxit,damping\n";
  for (const char* label : {"custom", "s99999999999999999999", "s10", "s2"})
    per_update += std::string("0,0,cg,1,0.01,1e-5,3,3,1e-4,nan,") + label + ",0.01,50,6\n";
  write_file(dir / "per_update.csv", per_update);
  write_file(dir / "eigen.csv", std::string(kEigenHeader) + "0,6,60,60,60,60,10,30,5000,0.1\n");
  std::vector<std::string> labels;
  for (const auto& s : fa::read_inversion(dir.path()).settings()) labels.push_back(s.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"s2", "s10", "custom", "s99999999999999999999"}));
}

TEST(InversionSettings, AFolderFromBeforeTheSettingsReadsAsOneSetting) {
  ScratchFolder dir;
  write_study(dir.path());
  const auto data = fa::read_inversion(dir.path());
  ASSERT_EQ(data.settings().size(), 1u);
  EXPECT_EQ(data.settings()[0].label, "s0");
  for (const auto& row : data.per_update) EXPECT_EQ(row.damping, 6);
  const Json s = fa::summarize_inversion(dir.path(), tables_only()).summary;
  EXPECT_FALSE(s.contains("settings"));
  EXPECT_FALSE(s.contains("by_setting"));
}

TEST(InversionFigures, DrawsTheAccuracyCostAndDampingFiguresForASettingsStudyOnly) {
  ASSERT_TRUE(fa::gnuplot_available()) << "gnuplot (Debian gnuplot-nox) is a dependency";
  ScratchFolder dir;
  write_settings_study(dir.path());
  const auto report = fa::summarize_inversion(dir.path());
  for (const char* stem : {"accuracy_cost", "damping"}) {
    for (const char* ext : {".dat", ".gp", ".png", ".svg"}) {
      const auto file = dir / (std::string(stem) + ext);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_NE(std::find(report.written.begin(), report.written.end(), file), report.written.end())
          << file;
    }
    const std::string png = read_file(dir / (std::string(stem) + ".png"));
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
  }
  // accuracy_cost: cg's block holds its two settings at the first damping, cheaper first.
  const std::string ac = read_file(dir / "accuracy_cost.dat");
  const auto cg = ac.find("# cg:");
  ASSERT_NE(cg, std::string::npos) << ac;
  EXPECT_LT(ac.find("\ns0 ", cg), ac.find("\ns1 ", cg));
  EXPECT_EQ(ac.find("\ns2 "), std::string::npos) << "only the first damping";
  // damping: one line per damping for cg, at d / λmax medians 0.06 and 0.6.
  std::istringstream dd(read_file(dir / "damping.dat"));
  std::vector<std::pair<double, double>> cg_points;
  for (std::string line; std::getline(dd, line);) {
    if (line.starts_with("# cg-") || (line.starts_with("#") && !cg_points.empty())) break;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double d = 0, ratio = 0;
    fields >> d >> ratio;
    cg_points.emplace_back(d, ratio);
  }
  ASSERT_EQ(cg_points.size(), 2u) << read_file(dir / "damping.dat");
  EXPECT_EQ(cg_points[0].first, 6);
  EXPECT_NEAR(cg_points[0].second, 0.06, 1e-12);
  EXPECT_EQ(cg_points[1].first, 60);
  EXPECT_NEAR(cg_points[1].second, 0.6, 1e-12);

  ScratchFolder single;
  write_study(single.path());
  fa::summarize_inversion(single.path());
  EXPECT_TRUE(std::filesystem::exists(single / "inversion.png"));
  EXPECT_FALSE(std::filesystem::exists(single / "accuracy_cost.png"));
  EXPECT_FALSE(std::filesystem::exists(single / "damping.png"));
}
