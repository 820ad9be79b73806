#pragma once
// run.json: the settings of one inversion study and where it ran (read by the analysis library,
// and by a replay of the run's log). The settings are one table (RunSettings::fields()) that
// writing and reading share; the rest of the file describes the machine and the run's totals.
//
// damping, solver_rtol and maxit are lists, the axes of the compared settings
// (inversion_study.hpp): the study compares every combination, and a live run steps with the first
// of each. run.json writes them as JSON arrays and the table of their combinations under
// "settings"; a run.json from before the lists, with a number for each, reads as one-element lists.

#include "fisherkit/bench/inversion_study.hpp"

#include <fisherkit/solvers/field_table.hpp>
#include <fisherkit/solvers/solve_method.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::bench {

struct RunSettings {
  std::string mode = "train";
  std::string preset = "ngdqn-cg";
  std::string regime = "default";
  std::string env = "CartPole-v0";
  int episodes = 100;
  std::string stepper = "cg";
  std::vector<double> damping = {6};
  std::vector<double> solver_rtol = {solvers::KrylovSettings{}.rtol};
  std::vector<int> maxit = {solvers::KrylovSettings{}.maxit};
  std::uint64_t seed = 0;
  int every = 1;
  std::string replay;
  std::vector<int> layers;
  std::string activation;
  std::string init = "glorot";
  int batch_size = 0;
  int memory_size = 0;
  double learning_rate = 0;
  // The reference's cross-check and the budget of the p × p methods (method_plan.hpp).
  int cross_check_max_params = static_cast<int>(ReferenceOptions{}.cross_check_max_params);
  int dense_every_update_max_params = static_cast<int>(DenseBudget{}.every_update_max_params);
  int dense_every = DenseBudget{}.every;
  int dense_max_params = static_cast<int>(DenseBudget{}.max_params);
  double memory_budget_gib = 0;

  static constexpr auto fields() {
    using solvers::at_least, solvers::field, solvers::greater_than;
    using R = RunSettings;
    using K = solvers::KrylovSettings;
    return std::tuple{
        field("mode", &R::mode, "train (live NGDQN) or replay (a Fisher log)"),
        field("preset", &R::preset, "the agent preset the run trained with"),
        field("regime", &R::regime,
              "the named bundle of settings the run started from (regime.hpp: default, paper)"),
        field("env", &R::env, "environment id"),
        field("episodes", &R::episodes, at_least(1), "training episodes (replay: of the log)"),
        field("stepper", &R::stepper, "the solve method that stepped the agent"),
        field("damping", &R::damping, greater_than(0),
              "dampings d of the compared systems (a live run steps with the first)"),
        field("solver_rtol", &R::solver_rtol, K::rtol_range, K::rtol_doc),
        field("maxit", &R::maxit, K::maxit_range, K::maxit_doc),
        field("seed", &R::seed, "run seed; also seeds the eigenvalue estimators' start vectors"),
        field("every", &R::every, at_least(1), "the comparison ran at every every-th update"),
        field("replay", &R::replay, "the log replayed (mode replay only)"),
        field("layers", &R::layers, at_least(1), "the Q-network's layer sizes, e.g. [4, 64, 2]"),
        field("activation", &R::activation, "hidden activation"),
        field("init", &R::init,
              "the agent's weight initialisation: glorot or normal (unknown: a replayed log "
              "without a run.json)"),
        field("batch_size", &R::batch_size, at_least(0), "minibatch size n"),
        field("memory_size", &R::memory_size, at_least(0), "replay memory capacity"),
        field("learning_rate", &R::learning_rate, at_least(0), "the agent's initial step size"),
        field("cross_check_max_params", &R::cross_check_max_params, at_least(0),
              "the p x p eigendecomposition cross-check ran up to this many parameters"),
        field("dense_every_update_max_params", &R::dense_every_update_max_params, at_least(0),
              "exact p x p methods ran at every compared update up to this many parameters"),
        field("dense_every", &R::dense_every, at_least(1),
              "above it, on every dense_every-th compared update"),
        field("dense_max_params", &R::dense_max_params, at_least(0),
              "exact p x p methods were skipped above this many parameters"),
        field("memory_budget_gib", &R::memory_budget_gib, at_least(0),
              "memory a p x p method may take (0: half of physical memory)"),
    };
  }
};

/// The list-valued settings (the axes of the compared settings).
inline constexpr std::string_view list_settings[] = {"damping", "solver_rtol", "maxit"};

/// Sets the list-valued setting `name` (one of list_settings) from comma-separated text such as
/// "1e-1,1e-2,1e-4": every element a number of the field's type within the field's range
/// (RunSettings::fields()), none empty, none twice. Throws std::invalid_argument naming the
/// offending element otherwise ("element 'x' of '1e-2,x' is not a number").
void set_list_setting(RunSettings& settings, std::string_view name, const std::string& text);

/// The study options of the settings: the compared settings' axes, seed, cross-check and dense
/// budget.
StudyOptions study_options(const RunSettings& settings);

/// The settings plus the table of compared settings ("settings": label, rtol, maxit, damping of
/// each combination, in the order of study_settings), cpu_model, git_revision, library_versions,
/// build (fisher::build_json: native or portable, the instruction set, the tanh), the plan
/// (method_schedule: each method's schedule, every and reason; cross_check: enabled and reason) and
/// the run's totals (updates compared, wall_seconds; null while the run is going).
nlohmann::ordered_json run_json(const RunSettings& settings, const StudyPlan& plan,
                                std::optional<std::int64_t> updates,
                                std::optional<double> wall_seconds);

/// Reads the settings back from a run.json: every setting must be present with its type and in
/// its range ("replay" only in replay mode), and every other key must be one run_json writes.
/// The budget settings, regime and init, which runs before them did not write, take their
/// defaults when absent; regime must be a known one and init glorot, normal or unknown. A list
/// setting given as a number (runs before the lists) reads as a one-element list. The lists must
/// be non-empty and without repeats.
/// Throws std::invalid_argument naming the key otherwise.
RunSettings run_settings_from_json(const nlohmann::json& j);

/// Writes `value` to path through a temporary file and a rename, so a reader never sees half a
/// file. Throws std::runtime_error naming the path.
void write_json_atomically(const std::filesystem::path& path, const nlohmann::ordered_json& value);

}  // namespace fisherkit::bench
