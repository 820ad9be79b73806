#pragma once
// Where env_rollout's actions come from: a fixed list, a seeded random policy, or an
// environment's heuristic controller.

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "fisherkit/envs/env.hpp"
#include "rollout_actions.hpp"

namespace fisherkit::envs::tools {

/// Chooses the next action from the current float32 observation; nullopt ends the rollout.
using Policy = std::function<std::optional<Action>(const std::vector<float>& obs)>;

/// Plays `actions` in order, then stops.
Policy list_policy(std::vector<Action> actions);

/// `steps` actions drawn uniformly (discrete: each index equally likely; continuous: each
/// component uniform within the bounds) from a std::mt19937_64 seeded with
/// std::seed_seq{low 32 bits of `seed`, high 32 bits}.
Policy random_policy(const Env& env, std::uint64_t seed, int steps);

/// `steps` actions of the environment's heuristic controller. Throws std::invalid_argument for
/// an environment without one ("no heuristic policy for CartPole-v0").
Policy heuristic_policy(const Env& env, int steps);

}  // namespace fisherkit::envs::tools
