#pragma once
// Acrobot-v1 as in gym 0.26.2 (classic_control/acrobot.py): "book" dynamics, one RK4 step over
// [0, dt] on the state augmented with the torque, angles wrapped into [-pi, pi] and velocities
// clamped before the terminal test, no torque noise; wrapped in a 500-step TimeLimit.

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "fisherkit/envs/env.hpp"

namespace fisherkit::envs {

class Acrobot final : public Env {
 public:
  /// The internal float64 state: theta1 (0 = link 1 hanging down), theta2 (relative to link 1),
  /// dtheta1, dtheta2.
  using State = std::array<double, 4>;

  std::string id() const override { return "Acrobot-v1"; }
  /// cos theta1, sin theta1, cos theta2, sin theta2, dtheta1, dtheta2.
  int observation_size() const override { return 6; }
  /// 0, 1, 2 apply torque -1, 0, +1 on the joint between the links.
  int num_actions() const override { return 3; }
  int max_episode_steps() const override { return 500; }
  double reward_threshold() const override { return -100.0; }

  /// Every component ~ U(-0.1, 0.1) from the environment's std::mt19937_64 (fisherkit::random's
  /// portable uniform), rounded to float32 as Gym does.
  std::vector<float> reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  StepResult step(int action) override;
  using Env::step_into;
  void step_into(int action, StepResult& out) override;
  StepResult step(const std::vector<double>& action) override;

  std::vector<double> observation64() const override;
  std::vector<double> state() const override;
  /// Sets the state as given (no float32 rounding: the golden cases start from exact values).
  void set_state(const std::vector<double>& state) override;
  int elapsed_steps() const override { return elapsed_; }

  /// The allocation-free core: integrates one dt with torque AVAIL_TORQUE[action], wraps and
  /// clamps, and returns `terminated`. No action checking or episode bookkeeping.
  static bool advance(State& s, int action);

 private:
  void write_observation(std::vector<float>& obs) const;

  std::mt19937_64 engine_;
  State state_{};
  int elapsed_ = 0;
  bool running_ = false;  // an episode was started (reset/set_state) and has not ended
};

}  // namespace fisherkit::envs
