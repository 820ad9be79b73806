#pragma once
// Argument and episode-state checks shared by the classic-control environments. The throwing
// paths are out of line so the hot step() path stays small.

#include <cstddef>
#include <string_view>
#include <vector>

namespace fisherkit::envs::detail {

/// Throws std::invalid_argument: `action` is not in [0, num_actions).
[[noreturn]] void throw_invalid_action(std::string_view env_id, int action, int num_actions);

/// Throws std::logic_error: step() after the episode ended (or before any reset).
[[noreturn]] void throw_not_running(std::string_view env_id, int elapsed_steps);

/// Throws std::logic_error: a continuous action passed to a discrete environment.
[[noreturn]] void throw_continuous_on_discrete(std::string_view env_id);

/// Throws std::invalid_argument unless `state` has `size` finite components.
void check_state(std::string_view env_id, const std::vector<double>& state, std::size_t size,
                 std::string_view layout);

}  // namespace fisherkit::envs::detail
