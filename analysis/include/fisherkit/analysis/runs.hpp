#pragma once
// Learning results from one or more `ngdqn train` run folders (config.json, episodes.csv and, once
// a run has finished, summary.json): best 100-episode averages, their spread across seeds per
// (env, preset), training curves and the paper's Figure 2 box plots.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fisherkit/analysis/gnuplot.hpp"
#include "fisherkit/analysis/paper_figure2.hpp"
#include "fisherkit/analysis/statistics.hpp"

namespace fisherkit::analysis {

/// Presets in the order tables and figures show them; others follow alphabetically.
inline const std::vector<std::string> kPresetOrder = {"ngdqn-minresqlp", "ngdqn-cg", "dqn",
                                                      "dqn-target"};

struct RunData {
  std::filesystem::path folder;
  std::string preset;
  std::string env;
  nlohmann::ordered_json seed;  ///< config.json's "seed" as written (normally an integer)
  nlohmann::ordered_json config;
  std::vector<std::int64_t> episode;
  std::vector<double> steps;
  std::vector<double> returns;
  std::vector<double> solve_seconds;
  std::vector<double> wall_seconds;
  nlohmann::ordered_json summary;  ///< summary.json, or null if the run has not written it
  /// A readable label: the folder's name.
  std::string label() const;
};

/// The run folders under `root`: `root` itself when it holds a config.json, else every folder
/// below it that holds config.json and an episodes.csv with at least one episode (a sweep folder:
/// DIR/runs/NAME; runs that have not finished an episode are left out), without descending into
/// run folders or hidden folders, in natural order (seed-2 before seed-10).
std::vector<std::filesystem::path> find_run_folders(const std::filesystem::path& root);

/// Each argument as a run folder when it holds a config.json, else the run folders under it
/// (find_run_folders), in order. InputError naming a folder that holds neither.
std::vector<std::filesystem::path> expand_run_folders(
    const std::vector<std::filesystem::path>& arguments);

/// Reads one run folder. InputError naming the file (and line/column) if config.json or
/// episodes.csv is missing or malformed, config.json lacks "preset", "env" or "seed", or a
/// return is not finite. summary.json is optional.
RunData read_run(const std::filesystem::path& folder);

struct RunResult {
  std::string label;
  std::string env;
  std::string preset;
  nlohmann::ordered_json seed;
  std::size_t episodes = 0;
  double total_steps = 0.0;
  /// Recomputed from episodes.csv with Gym's rule; empty if fewer than `window` episodes.
  std::optional<double> best_average;
  /// summary.json's best_100_episode_average, if present.
  std::optional<double> reported_best_average;
  /// True when summary.json's value was compared: both values exist and summary.json's
  /// "episodes" (if given) equals the episodes in episodes.csv (a live run's summary.json lags).
  bool reported_compared = false;
  /// False when compared and different by more than 1e-9 (relative to max(1, |value|)).
  bool reported_agrees = true;
  double mean_solve_seconds = 0.0;  ///< mean over episodes of the per-episode average solve time
  /// The run's wall time: episodes.csv's last wall_seconds (cumulative since the run started),
  /// else summary.json's wall_seconds, else empty.
  std::optional<double> wall_seconds;
  /// The config.json fields other than seed whose values differ between the runs of this
  /// (env, preset), with this run's values: `key=value` joined by spaces, keys in alphabetical
  /// order, numbers shortest, lists as 64x64. Empty when only seeds differ. Runs are grouped by
  /// (env, preset, settings).
  std::string settings;
};

struct GroupResult {
  std::string env;
  std::string preset;
  std::size_t runs = 0;         ///< runs in the group
  std::size_t scored_runs = 0;  ///< runs with at least `window` episodes
  Summary best_average;         ///< over the scored runs (mean, median, q1, q3, ...)
  std::string settings;         ///< what sets this group apart within its (env, preset), or ""
  /// The preset, then the settings if any: the group's name in figures.
  std::string label() const { return settings.empty() ? preset : preset + " " + settings; }
};

struct RunsAnalysis {
  std::vector<RunResult> runs;  ///< in input order
  /// by env (alphabetical), then preset (kPresetOrder), then settings
  std::vector<GroupResult> groups;
};

RunsAnalysis analyze_runs(const std::vector<RunData>& runs, std::size_t window = 100);

/// The paper's Figure 2 score to set beside a group: only for a group the paper ran (its env and
/// preset, nothing else varied) scored by the paper's 100-episode window.
std::optional<PaperScore> paper_score_for(const GroupResult& group, std::size_t window);

/// With `paper_reference`, each group the paper ran carries its score ("paper").
nlohmann::ordered_json runs_summary_json(const RunsAnalysis& analysis, std::size_t window = 100,
                                         bool paper_reference = false);
/// runs.csv: label,env,preset,seed,episodes,total_steps,best_average,reported_best_average,
/// reported_compared,reported_agrees,mean_solve_seconds,wall_seconds,settings (empty field: no
/// value)
std::string runs_csv(const RunsAnalysis& analysis);
/// groups.csv: env,preset,runs,scored_runs,mean,median,q1,q3,iqr,min,max,settings
std::string groups_csv(const RunsAnalysis& analysis);
/// With `paper_reference`, the groups table gains a column of the paper's scores.
std::string runs_markdown(const RunsAnalysis& analysis, std::size_t window = 100,
                          bool paper_reference = false);

/// Writes training_curves.dat/.gp (one panel per env: per preset the mean over seeds of the runs'
/// `window`-episode moving averages with a band from Q1 to Q3), training_runs.dat/.gp (each run's
/// moving average) and best100_boxplot.dat/.gp (one panel per env: a box per preset of the best
/// averages, every run as a point, as in the paper's Figure 2; with `paper_reference` the paper's
/// median and spread beside each box it has, from best100_paper.dat) and runs gnuplot on each,
/// making PNG and SVG. Returns the files written. PlotError if gnuplot fails.
std::vector<std::filesystem::path> draw_runs_figures(const std::vector<RunData>& runs,
                                                     const RunsAnalysis& analysis,
                                                     const std::filesystem::path& out_dir,
                                                     const GnuplotOptions& gnuplot = {},
                                                     std::size_t window = 100,
                                                     bool paper_reference = false);

struct RunsOptions {
  std::filesystem::path out_dir;  ///< required
  bool figures = true;
  GnuplotOptions gnuplot;
  std::size_t window = 100;  ///< the scoring and moving-average window (Gym: 100)
  /// The paper's Figure 2 scores beside the groups it ran, in the tables and the box plot; needs
  /// window 100 (std::invalid_argument otherwise), the paper's score.
  bool paper_reference = false;
};

struct RunsReport {
  RunsAnalysis analysis;
  nlohmann::ordered_json summary;
  std::vector<std::filesystem::path> written;
};

/// Reads every folder (all before writing anything: InputError on the first bad one), writes
/// runs.csv, groups.csv, summary.md and summary.json into out_dir (atomically), then the figures.
RunsReport summarize_runs(const std::vector<std::filesystem::path>& folders,
                          const RunsOptions& options);

}  // namespace fisherkit::analysis
