#pragma once
// A spec expanded into its runs, each with its resolved and validated ngdqn configuration and the
// folder name it lives in, and the layout of a sweep folder.
//
// Folder names are made from the parameters alone, so the same spec always finds the same folders:
//   <env>__<preset>[__<key>=<value>]...__seed-<seed>
// with the overrides (set and grid) sorted by key; numbers in their shortest round-trip form
// (0.1, 1e-08), lists of integers joined by 'x' (hidden_layers=64x64), any character outside
// [A-Za-z0-9._+=-] as '_'. A name longer than 220 characters keeps its first 190, then
// "__h<16 hex digits of a hash of the full name>__seed-<seed>".

#include "fisherkit/agent/config.hpp"
#include "fisherkit/sweep/spec.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <vector>

namespace fisherkit::sweep {

/// One `--set key=value` of a run, the value as ngdqn parses it.
struct Override {
  std::string key;
  std::string value;
  bool operator==(const Override&) const = default;
};

struct PlannedRun {
  std::string name;  ///< its folder under DIR/runs/
  std::string env;
  std::string preset;
  std::uint64_t seed = 0;
  int episodes = 0;
  int time_budget_seconds = 0;      ///< ngdqn --time-budget (0: none)
  std::vector<Override> overrides;  ///< set and grid values, sorted by key
  agent::Config config;             ///< resolved exactly as `ngdqn train` resolves it
  nlohmann::json config_json;       ///< agent::to_json(config): what its config.json must hold
};

struct Plan {
  Spec spec;
  std::vector<PlannedRun>
      runs;  ///< parts in order; in each: env, preset, grid (last key fastest), seed
  const PlannedRun* find(const std::string& name) const;
};

/// Expands the spec and validates every run's configuration with the agent (make_preset,
/// apply_override, validate). SpecError listing every bad value (each named once, with the runs
/// it affects counted) and every folder name two runs would share.
Plan make_plan(const Spec& spec);

/// The folder name of a run (see the top of this file).
std::string run_name(const std::string& env, const std::string& preset,
                     const std::vector<Override>& overrides, std::uint64_t seed);

/// A JSON value of a spec as ngdqn's `--set` parses it: numbers in the shortest text that reads
/// back to the same double (integers as integers), true/false, strings as they are, lists of
/// integers as "64,64".
std::string override_text(const nlohmann::json& value);

/// The runs whose name matches `match` (all when it is empty), in plan order.
std::vector<const PlannedRun*> select_runs(const Plan& plan,
                                           const std::optional<std::regex>& match);

// The layout of a sweep folder DIR.
std::filesystem::path runs_dir(const std::filesystem::path& sweep_dir);  ///< DIR/runs
std::filesystem::path run_dir(const std::filesystem::path& sweep_dir, const PlannedRun& run);
std::filesystem::path plan_file(const std::filesystem::path& sweep_dir);     ///< DIR/sweep.json
std::filesystem::path analysis_dir(const std::filesystem::path& sweep_dir);  ///< DIR/analysis
std::filesystem::path slurm_dir(const std::filesystem::path& sweep_dir);     ///< DIR/slurm
// Files the sweep adds to a run folder.
inline constexpr const char* kRunLog = "ngdqn.log";         ///< every attempt's output, appended
inline constexpr const char* kAttempts = "attempts.jsonl";  ///< one line per ended attempt
inline constexpr const char* kLock = "sweep.lock";          ///< flock-held while it runs

/// The `ngdqn train` arguments that start `run` afresh in `folder`.
std::vector<std::string> fresh_arguments(const Plan& plan, const PlannedRun& run,
                                         const std::filesystem::path& folder);
/// The arguments that continue it (`train --resume folder --time-budget B`): the spec's budget,
/// not the one recorded in the folder, so raising it in the spec extends a run it had stopped.
std::vector<std::string> resume_arguments(const PlannedRun& run,
                                          const std::filesystem::path& folder);

/// DIR/sweep.json: {"format": 1, "name", "spec": the spec as given, "runs": [names in order]}.
nlohmann::json plan_json(const Plan& plan);
/// Reads DIR/sweep.json and re-plans its spec. SpecError if it is missing or malformed.
Plan read_plan(const std::filesystem::path& sweep_dir);
/// Writes DIR/sweep.json atomically.
void write_plan(const Plan& plan, const std::filesystem::path& sweep_dir);

/// Writes text to a file atomically (temporary file beside it, then rename).
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

}  // namespace fisherkit::sweep
