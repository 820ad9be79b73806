#pragma once
// summary.json of a run folder.

#include "fisherkit/agent/trainer.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace fisherkit::agent {

/// {"preset", "env", "seed", "algorithm", "solver", "status", "message", "episodes",
///  "total_steps", "updates", "wall_seconds", "best_100_episode_average" (null before 100
///  episodes), "mean_return", "mean_update_seconds", "mean_solve_seconds",
///  "mean_solver_iterations"}. status is "completed", "running", "fault" or "time_budget" (`train
///  --time-budget` stopped the run before its episodes were done).
nlohmann::json run_summary(const Trainer& trainer, const std::string& status,
                           const std::string& message = "");

/// Writes `j` to `path` atomically (temporary file, then rename), indented.
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace fisherkit::agent
