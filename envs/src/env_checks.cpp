#include "env_checks.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fisherkit::envs::detail {

void throw_invalid_action(std::string_view env_id, int action, int num_actions) {
  throw std::invalid_argument(std::string(env_id) + ": invalid action " + std::to_string(action) +
                              " (valid actions are 0.." + std::to_string(num_actions - 1) + ")");
}

void throw_not_running(std::string_view env_id, int elapsed_steps) {
  if (elapsed_steps == 0) {
    throw std::logic_error(std::string(env_id) +
                           ": step() called before reset(); call reset() or set_state() first");
  }
  throw std::logic_error(std::string(env_id) + ": step() called after the episode ended (at step " +
                         std::to_string(elapsed_steps) + "); call reset() first");
}

void throw_continuous_on_discrete(std::string_view env_id) {
  throw std::logic_error(std::string(env_id) +
                         ": has discrete actions; call step(int), not step(vector<double>)");
}

void check_state(std::string_view env_id, const std::vector<double>& state, std::size_t size,
                 std::string_view layout) {
  if (state.size() != size) {
    throw std::invalid_argument(std::string(env_id) + ": state must have " + std::to_string(size) +
                                " components (" + std::string(layout) + "), got " +
                                std::to_string(state.size()));
  }
  for (std::size_t i = 0; i < size; ++i) {
    if (!std::isfinite(state[i])) {
      throw std::invalid_argument(std::string(env_id) + ": state component " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

}  // namespace fisherkit::envs::detail
