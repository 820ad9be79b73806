#pragma once
// run.json: the settings of one inversion study and where it ran (read by the analysis library).

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace fisherkit::bench {

struct RunSettings {
  std::string mode = "train";  ///< "train" (live NGDQN) or "replay" (a Fisher log)
  std::string preset = "ngdqn-cg";
  std::string env = "CartPole-v0";
  int episodes = 100;
  std::string stepper = "cg";  ///< the solver that stepped the agent
  double damping = 6;
  double solver_rtol = 1e-4;
  int maxit = 50;
  std::uint64_t seed = 0;
  int every = 1;            ///< the comparison ran at every `every`-th update
  std::string replay;       ///< the log replayed (mode "replay")
  std::vector<int> layers;  ///< the Q-network, e.g. {4, 64, 2}
  std::string activation;
  int batch_size = 0;
  int memory_size = 0;
  double learning_rate = 0;
};

/// The settings plus cpu_model, git_revision, library_versions, and the run's totals (updates
/// compared, wall_seconds; null while the run is going).
nlohmann::ordered_json run_json(const RunSettings& settings, std::optional<std::int64_t> updates,
                                std::optional<double> wall_seconds);

/// Writes `value` to path through a temporary file and a rename, so a reader never sees half a
/// file. Throws std::runtime_error naming the path.
void write_json_atomically(const std::filesystem::path& path, const nlohmann::ordered_json& value);

}  // namespace fisherkit::bench
