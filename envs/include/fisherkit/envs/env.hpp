#pragma once
// The Gym-style environment interface the agent trains on.
// reset(seed) seeds the environment's own engine (as Gym's reset(seed=...) does); reset() without
// a seed continues that engine. The numbers differ from numpy's generator: the engine is
// std::mt19937_64, so only the distributions, not the draws, match Gym. Every draw goes through
// fisherkit::random's portable mappings: the same numbers with any standard library.

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::envs {

/// What step() returns: the observation the env hands the agent (float32, as Gym's), the reward,
/// and Gym's two end flags (both can be true on the same step).
struct StepResult {
  std::vector<float> obs;
  double reward = 0;
  bool terminated = false;
  bool truncated = false;
};

/// Continuous action bounds (per component), for the continuous environments.
struct BoxBounds {
  std::vector<double> low, high;
};

class Env {
 public:
  virtual ~Env() = default;

  /// Gym id, e.g. "CartPole-v0".
  virtual std::string id() const = 0;
  virtual int observation_size() const = 0;
  /// Number of discrete actions; 0 for a continuous environment (see action_bounds()).
  virtual int num_actions() const = 0;
  virtual std::optional<BoxBounds> action_bounds() const { return std::nullopt; }
  virtual int max_episode_steps() const = 0;
  virtual double reward_threshold() const = 0;

  /// Starts an episode; a seed re-seeds the environment's engine first.
  virtual std::vector<float> reset(std::optional<std::uint64_t> seed = std::nullopt) = 0;
  /// A discrete action in [0, num_actions()). Throws std::invalid_argument on an invalid action
  /// and std::logic_error on a step after the episode ended without a reset.
  virtual StepResult step(int action) = 0;
  /// A continuous action (clipped to the bounds, as Gym does). Throws std::logic_error on a
  /// discrete environment.
  virtual StepResult step(const std::vector<double>& action) = 0;
  /// step() writing into `out` and reusing its observation buffer, so a training loop that keeps
  /// one StepResult allocates nothing per step. Same checks and exceptions as step(). The
  /// defaults forward to step(); environments with a cheap step override them.
  virtual void step_into(int action, StepResult& out) { out = step(action); }
  virtual void step_into(const std::vector<double>& action, StepResult& out) { out = step(action); }

  /// The observation before the float32 cast (Gym computes it in float64).
  virtual std::vector<double> observation64() const = 0;
  /// The internal double-precision state (CartPole x, x_dot, theta, theta_dot; Acrobot theta1,
  /// theta2, dtheta1, dtheta2; LunarLander the lander body's x, y, vx, vy, angle, omega).
  virtual std::vector<double> state() const = 0;
  /// Sets the internal state and starts an episode there (classic control only; LunarLander
  /// throws std::logic_error).
  virtual void set_state(const std::vector<double>& state) = 0;
  /// Steps taken since the last reset.
  virtual int elapsed_steps() const = 0;
};

/// Creates an environment by Gym id: CartPole-v0, CartPole-v1, Acrobot-v1, LunarLander-v2,
/// LunarLanderContinuous-v2. Throws std::invalid_argument naming the known ids otherwise.
std::unique_ptr<Env> make(std::string_view id);

/// The ids make() knows.
std::vector<std::string> registered_ids();

}  // namespace fisherkit::envs
