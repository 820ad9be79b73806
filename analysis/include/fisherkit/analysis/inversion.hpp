#pragma once
// The inversion study's summary and figures, computed only from what bench_inversion wrote into
// its folder: per_update.csv, eigen.csv and (optionally) run.json.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fisherkit/analysis/gnuplot.hpp"

namespace fisherkit::analysis {

/// The methods in the order the tables and figures show them: the solvers' registry order
/// (solvers/method_registry.hpp); methods it does not know follow in the order of first
/// appearance in per_update.csv.
std::vector<std::string> inversion_method_order();

/// One row of per_update.csv.
struct UpdateRow {
  std::int64_t update = 0;
  std::int64_t episode = 0;
  std::string method;
  double step_norm = 0.0;
  double angle_to_exact = 0.0;  ///< radians
  double relative_residual = 0.0;
  double iterations = 0.0;
  double operator_applications = 0.0;
  double seconds = 0.0;  ///< per solve
  /// Radians to the p × p eigendecomposition's step (NaN where it was not computed, or in a
  /// folder from before the column).
  double angle_to_cross_check = std::nan("");
  /// The compared setting (s0, s1, … ; s0 in a folder from before the column), its Krylov
  /// tolerance and cap (NaN for the methods that do not read them) and its damping (in a folder
  /// from before the column: eigen.csv's damping of the update).
  std::string setting = "s0";
  double rtol = std::nan("");
  double maxit = std::nan("");
  double damping = std::nan("");
};

/// One compared setting: a combination of a Krylov tolerance, cap and damping.
struct SettingInfo {
  std::string label;
  double rtol = std::nan("");  ///< NaN when no Krylov method ran under it
  double maxit = std::nan("");
  double damping = std::nan("");
};

/// One row of eigen.csv.
struct EigenRow {
  std::int64_t update = 0;
  double damping = 0.0;
  double lambda_max_exact = 0.0;
  double lambda_max_power = 0.0;
  double lambda_max_lanczos = 0.0;
  double lambda_max_paper = 0.0;
  double power_operator_applications = 0.0;
  double lanczos_operator_applications = 0.0;
  double paper_operator_applications = 0.0;
  double exact_step_norm = 0.0;  ///< norm of the reference step
  /// The p × p eigendecomposition's λmax and the relative difference of its step from the
  /// reference step (NaN where not computed, or in a folder from before the columns).
  double lambda_max_cross_check = std::nan("");
  double cross_check_step_difference = std::nan("");
};

struct InversionData {
  std::filesystem::path folder;
  std::vector<UpdateRow> per_update;
  std::vector<EigenRow> eigen;
  nlohmann::ordered_json run;  ///< run.json as written, or null if the folder has none
  /// Whether the files have the cross-check columns (angle_to_cross_check, lambda_max_cross_check,
  /// cross_check_step_difference).
  bool has_cross_check = false;
  /// Methods present, in inversion_method_order() first, then in order of appearance.
  std::vector<std::string> methods() const;
  /// The settings present, by their index (s0 first): the stepping setting of a live run.
  std::vector<SettingInfo> settings() const;
  /// The dampings of eigen.csv in their order of first appearance (the order of the list).
  std::vector<double> dampings() const;
};

/// True for the Krylov methods of the registry (those that read rtol and maxit).
bool is_krylov_method(const std::string& method);

/// Reads per_update.csv, eigen.csv (both required, with the columns of the bench_inversion
/// contract; the cross-check and setting columns are read when present, other extra columns are
/// ignored) and run.json (optional). InputError naming the file, line and column on anything
/// missing or malformed, a damping that is not finite and > 0, or an (update, damping) listed
/// twice in eigen.csv.
InversionData read_inversion(const std::filesystem::path& folder);

/// The summary as JSON (see summary.json in the README): for each method the Summary (count,
/// non_finite, mean, min, q1, median, q3, max, iqr) of step_norm, angle_to_exact,
/// relative_residual, iterations, operator_applications, seconds and of step_norm /
/// exact_step_norm, its median time divided by Gauss-Jordan's median time and the inverse
/// (speed-up), and the Summary of the per-update time ratio; the Summary of damping,
/// lambda_max_exact and damping / lambda_max_exact with the fraction of updates in [0.05, 0.10];
/// for each λmax estimator (power, lanczos, paper) the Summary of its relative error
/// |est − exact| / |exact|, the fractions within 1e-2 and 1e-6, and the Summary of its operator
/// applications; the run's settings under "run"; with the cross-check columns, each method's
/// Summary of angle_to_cross_check and, under "reference_cross_check", the updates checked and the
/// Summary of the two references' step difference and λmax relative difference; run.json's
/// method_schedule and cross_check (which methods did not run at every update, and why); for a
/// paper-regime run, "paper_figure3" (paper_figure3_comparison).
/// "methods" and the eigenvalue summaries are those of the first setting (s0) and its damping.
/// With more than one setting: "settings" (label, rtol, maxit, damping and the Summary of
/// d / λmax of each), "by_setting" (every method's metrics above per setting, a method under the
/// settings it ran under) and "by_damping" (per damping: the Summary of ‖x*‖ and of d / λmax).
/// Step-norm and time ratios pair rows of the same update and damping.
nlohmann::ordered_json inversion_summary(const InversionData& data);

/// A range [low, high] read off a figure.
struct Band {
  double low = 0.0;
  double high = 0.0;
};

/// The paper's Figure 3 (CartPole-v0, ≈1,650 batches; ngdqn.md §6, read from the PDF figure:
/// 100-batch moving averages), the bands a paper-regime study is drawn and tabulated against.
/// The norm ratio is the "10–15 % shorter" (≈ 0.16 / 0.185); the times are per batch on
/// the authors' machine, not this one.
struct PaperFigure3 {
  Band krylov_step_norm{0.15, 0.17};   ///< MINRES-QLP ≈ LinCG
  Band exact_step_norm{0.175, 0.195};  ///< the true inverse
  Band step_norm_ratio{0.85, 0.90};    ///< ‖x‖ / ‖x*‖ of the Krylov steps
  Band angle{0.04, 0.075};             ///< radians, both Krylov methods
  Band lambda_max{68.0, 92.0};
  Band damping_over_lambda_max{0.05, 0.10};  ///< §7: "most often between 5% to 10%"
  Band cg_seconds{1e-3, 2e-3};
  Band minres_qlp_seconds{5e-3, 10e-3};
  Band exact_seconds{25e-3, 45e-3};  ///< the true inverse (our gauss-jordan)
};
inline constexpr PaperFigure3 kPaperFigure3{};

/// Whether run.json says the study ran in the paper regime (bench_inversion --regime paper).
bool is_paper_regime(const InversionData& data);

/// The paper-vs-ours table for Figure 3: for λmax, d / λmax and the CG, MINRES-QLP and exact
/// (reference and Gauss-Jordan) steps' norms, norm ratios, angles and times: the paper's band, our
/// Summary over the updates, the range of our `window`-update moving average and the fraction of
/// it inside the band; then the checks of issue 12 as values with their targets (median λmax in
/// [60, 100]; d / λmax in [5 %, 10 %] on at least 60 % of the updates; median CG and MINRES-QLP
/// angles in [0.03, 0.09] rad). Methods the folder lacks give null rows.
nlohmann::ordered_json paper_figure3_comparison(const InversionData& data,
                                                std::size_t window = 100);

/// The summary as Markdown: a settings list, one table of the methods, the methods not run at every
/// compared update with their reasons, the cross-check, one table of λmax and damping; with
/// "paper_figure3", the paper-vs-ours table and the checks.
std::string inversion_markdown(const nlohmann::ordered_json& summary);

/// Writes into `out_dir` the data file inversion.dat and the scripts inversion.gp and
/// lambda_max_estimators.gp (with lambda_max_estimators.dat), then runs gnuplot on both:
/// inversion.png/.svg (2×2 panels: step norms, angles to the exact step (log), seconds per solve
/// (log), λmax with the damping, against the update, raw values as dots and `window`-update moving
/// averages as lines) and lambda_max_estimators.png/.svg (relative error of each estimator, log).
/// With more than one setting also accuracy_cost.png/.svg (at the first damping: the angle to the
/// exact step and ‖x‖ / ‖x*‖ against operator applications and against seconds, log axes, one
/// curve per method through the medians of its settings with IQR bars), and with more than one
/// damping damping.png/.svg (per Krylov method, at the first tolerance and cap: the angle,
/// iterations and ‖x‖ against each damping's median d / λmax, log axis, medians with IQR bars).
/// inversion and lambda_max_estimators show the first setting (s0) and its damping.
/// A paper-regime run's figure has the paper's Figure 3 bands shaded on its panels and a fifth
/// panel, the norm ratio ‖x‖ / ‖x*‖ (3×2 panels).
/// Returns the files written. PlotError if gnuplot fails.
std::vector<std::filesystem::path> draw_inversion_figures(const InversionData& data,
                                                          const std::filesystem::path& out_dir,
                                                          const GnuplotOptions& gnuplot = {},
                                                          std::size_t window = 100);

struct InversionOptions {
  /// Where summary.json, summary.md and the figures go; empty means the input folder itself.
  std::filesystem::path out_dir;
  bool figures = true;  ///< false: tables only, gnuplot is not needed
  GnuplotOptions gnuplot;
  std::size_t moving_average_window = 100;
};

struct InversionReport {
  nlohmann::ordered_json summary;
  std::string markdown;
  std::vector<std::filesystem::path> written;  ///< every file written, in order
};

/// Everything at once, as bench_inversion does at its end and `analyze inversion` does: reads the
/// folder, writes summary.json and summary.md (each atomically: an old file is replaced only by a
/// complete new one), then the figures. Bad input is detected before anything is written
/// (InputError); a gnuplot failure (PlotError) leaves the tables in place.
InversionReport summarize_inversion(const std::filesystem::path& folder,
                                    const InversionOptions& options = {});

}  // namespace fisherkit::analysis
