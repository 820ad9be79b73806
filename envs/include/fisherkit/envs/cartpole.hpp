#pragma once
// CartPole-v0 / CartPole-v1 as in gym 0.26.2 (classic_control/cartpole.py, Euler integrator),
// wrapped in a Gym-style TimeLimit. The two versions share the dynamics and differ only in the
// time limit (200 / 500 steps) and the reward threshold (195 / 475).

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "fisherkit/envs/env.hpp"

namespace fisherkit::envs {

class CartPole final : public Env {
 public:
  enum class Version { v0, v1 };

  /// The internal float64 state: x, x_dot, theta, theta_dot (theta = 0 upright, > 0 leans to +x).
  using State = std::array<double, 4>;

  explicit CartPole(Version version = Version::v1);

  std::string id() const override;
  int observation_size() const override { return 4; }
  int num_actions() const override { return 2; }
  int max_episode_steps() const override;
  double reward_threshold() const override;

  /// Every component ~ U(-0.05, 0.05) from the environment's std::mt19937_64 (fisherkit::random's
  /// portable uniform).
  std::vector<float> reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  /// Action 0 pushes left (-10 N), 1 pushes right (+10 N).
  StepResult step(int action) override;
  using Env::step_into;
  void step_into(int action, StepResult& out) override;
  StepResult step(const std::vector<double>& action) override;

  std::vector<double> observation64() const override;
  std::vector<double> state() const override;
  void set_state(const std::vector<double>& state) override;
  int elapsed_steps() const override { return elapsed_; }

  /// The allocation-free core: one Euler step of the raw state, returning `terminated`. Exposed
  /// for benchmarks and tests; it does no action checking, time limit or episode bookkeeping.
  static bool advance(State& s, int action);

 private:
  void require_running(int action) const;

  Version version_;
  int limit_;  // max_episode_steps(), kept at hand for the hot path
  std::mt19937_64 engine_;
  State state_{};
  int elapsed_ = 0;
  bool running_ = false;  // an episode was started (reset/set_state) and has not ended
};

}  // namespace fisherkit::envs
