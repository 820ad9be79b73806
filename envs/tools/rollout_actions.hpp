#pragma once
// Actions as env_rollout reads, applies and writes them.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fisherkit/envs/env.hpp"

namespace fisherkit::envs::tools {

/// A discrete action index, or (for a continuous environment) a vector of components.
struct Action {
  int discrete = -1;
  std::vector<double> continuous;  // non-empty exactly for a continuous environment
};

/// Parses an action list: actions separated by commas and/or white space. A discrete action is
/// an integer in [0, num_actions); a continuous one is its components separated by ':' (e.g.
/// "0.5:-1"), one per action dimension. Throws std::invalid_argument naming the bad token.
std::vector<Action> parse_actions(std::string_view text, const Env& env);

/// Steps `env` with `action`, discrete or continuous as the action is.
StepResult apply(Env& env, const Action& action);

/// The CSV `action` column: the index, or the components ("%.17g") joined by ':'.
std::string format_action(const Action& action);

/// Strict number parsing for the command line (the whole text must be the number).
double parse_double(std::string_view text, std::string_view what);
std::int64_t parse_int(std::string_view text, std::string_view what);
std::uint64_t parse_uint64(std::string_view text, std::string_view what);

/// Splits on commas and white space, dropping empty pieces.
std::vector<std::string_view> split_list(std::string_view text);

}  // namespace fisherkit::envs::tools
