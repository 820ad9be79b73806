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
/// method_schedule and cross_check (which methods did not run at every update, and why).
/// "methods" and the eigenvalue summaries are those of the first setting (s0) and its damping.
/// With more than one setting: "settings" (label, rtol, maxit, damping and the Summary of
/// d / λmax of each), "by_setting" (every method's metrics above per setting, a method under the
/// settings it ran under) and "by_damping" (per damping: the Summary of ‖x*‖ and of d / λmax).
/// Step-norm and time ratios pair rows of the same update and damping.
nlohmann::ordered_json inversion_summary(const InversionData& data);

/// The summary as Markdown: a settings list, one table of the methods, the methods not run at every
/// compared update with their reasons, the cross-check, one table of λmax and damping.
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
