#pragma once
// A sweep spec: the JSON file naming environments × presets × seeds × overrides (README "Sweeps").
//
//   {"envs": ["CartPole-v0"], "presets": ["ngdqn-cg", "dqn-target"], "seeds": [1, 2, 3],
//    "episodes": 2000, "grid": {"learning_rate": [0.01, 0.1]}, "set": {"batch_size": 128},
//    "checkpoint_every": 50, "time_budget": {"LunarLander-v2": 21600}}
//
// Reading a spec checks its shape (keys, types, duplicates); the values of `grid` and `set` are
// checked against the agent's configuration when the spec is planned (plan.hpp).

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fisherkit::sweep {

/// Everything wrong with a spec, each problem naming its key and value. The message joins them.
class SpecError : public std::runtime_error {
 public:
  explicit SpecError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// One block of runs: the Cartesian product envs × presets × grid × seeds, with `set` on every run.
struct SpecPart {
  std::vector<std::string> envs;
  std::vector<std::string> presets;
  std::vector<std::uint64_t> seeds;
  /// Episodes of every run; empty: per environment from episodes_by_env, else the preset's default.
  std::optional<int> episodes;
  std::map<std::string, int> episodes_by_env;
  /// Training time each run may take, in seconds (ngdqn --time-budget): a run stops at the first
  /// episode end past it and counts as done. Empty: per environment from time_budget_by_env, else
  /// none.
  std::optional<int> time_budget;
  std::map<std::string, int> time_budget_by_env;
  /// ngdqn config field -> the values it takes (a Cartesian product over the keys).
  std::map<std::string, std::vector<nlohmann::json>> grid;
  /// ngdqn config field -> the value every run gets.
  std::map<std::string, nlohmann::json> set;
};

struct Spec {
  std::string name;         ///< "name" (optional; default: the spec file's stem)
  std::string description;  ///< "description" (optional, informational)
  std::vector<SpecPart> parts;
  int checkpoint_every = 50;  ///< ngdqn --checkpoint-every (0: never; then a kill restarts a run)
  bool log_fisher = false;    ///< NGDQN runs record RUN/fisher.h5 (DQN runs have no Fisher solves)
  int log_every = 1;          ///< ngdqn --log-every
  std::optional<int> log_episodes;  ///< ngdqn --log-episodes (empty: every episode)
  /// The sweep's analysis sets the paper's Figure 2 scores beside the groups the paper ran
  /// (`analyze runs --paper-reference`), locally and in the Slurm aggregation job.
  bool paper_reference = false;
  nlohmann::json source;  ///< the spec as read
};

/// The spec keys, top level and within a part.
const std::vector<std::string>& spec_keys();
const std::vector<std::string>& part_keys();

/// Checks the shape of a spec. SpecError listing every problem.
Spec parse_spec(const nlohmann::json& j, const std::string& default_name = "sweep");
/// Reads and parses a spec file (SpecError also when it cannot be read or is not JSON).
Spec read_spec(const std::filesystem::path& file);

}  // namespace fisherkit::sweep
