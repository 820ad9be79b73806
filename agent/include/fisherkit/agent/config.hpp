#pragma once
// The resolved configuration of one training run: every field needed to rerun it, a preset per
// (algorithm, environment) pair from the paper's selected configurations, command-line overrides
// by field name, and validation that reports everything wrong before anything runs.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::agent {

/// Which optimiser steps the Q-network.
enum class Algorithm { ngdqn, dqn };

/// How ε decays: the paper's ε ← max(floor, decay·ε) (NGDQN), or Baselines' linear ramp from
/// epsilon_start to epsilon_final over exploration_fraction of the run's maximum steps (DQN).
enum class ExplorationKind { multiplicative, linear };

/// Granularity of the multiplicative decay (ngdqn.md §5: the first author's DQN decays per step).
enum class DecayEvery { step, episode };

/// The TD loss: squared error (NGDQN, ngdqn.md §2) or Huber with huber_delta (Baselines' DQN).
enum class LossKind { squared, huber };

/// Gradient-norm clipping (DQN): none, per tensor (each weight matrix and each bias vector on its
/// own, as Baselines' tf.clip_by_norm per variable does) or on the global norm of g.
enum class ClipKind { none, per_tensor, global };

struct Config {
  // Identity of the run.
  std::string preset = "ngdqn-minresqlp";
  std::string env = "CartPole-v0";
  std::uint64_t seed = 0;
  int episodes = 2000;  ///< episodes run by `train` (the paper's Table 1)

  Algorithm algorithm = Algorithm::ngdqn;

  // Q-network (ngdqn.md §5: CartPole [64], Acrobot [64, 64], LunarLander [256, 128]).
  std::vector<int> hidden_layers{64};
  std::string activation = "tanh";  ///< "tanh" or "relu"

  // TD learning.
  double gamma = 1.0;                   ///< discount (Baselines' default, the paper's App. A)
  bool bootstrap_on_truncated = false;  ///< false: a time-limit end is terminal (Gym of the era)
  LossKind loss = LossKind::squared;
  double huber_delta = 1.0;

  // Replay.
  int memory_size = 50000;
  int batch_size = 128;
  /// Baselines samples uniformly with replacement (replay_buffer.py); NGDQN's sampler was never
  /// published, so the same default is used for both.
  bool sample_with_replacement = true;
  /// Updates follow every environment step once the memory holds at least
  /// max(learning_starts, batch_size) transitions (NGDQN: 0, i.e. as soon as it holds a batch).
  int learning_starts = 0;

  // Exploration.
  ExplorationKind exploration = ExplorationKind::multiplicative;
  double epsilon_start = 1.0;
  double epsilon_decay = 0.995;  ///< multiplicative factor (paper App. A)
  double epsilon_final = 0.02;   ///< floor (multiplicative) or end value (linear)
  DecayEvery epsilon_decay_every = DecayEvery::step;
  /// Linear schedule length as a fraction of episodes × max_episode_steps (Baselines' templates).
  double exploration_fraction = 0.01;

  // Step size.
  double learning_rate = 0.01;
  /// α ← α (1 − learning_rate_decay) after every update (paper §5: 7e-5 for NGDQN; 0 for DQN).
  double learning_rate_decay = 7e-5;

  // Natural gradient (NGDQN).
  std::string solver = "minres-qlp";  ///< minres-qlp, cg, cholesky, gauss-jordan, cholmod, woodbury
  double solver_rtol = 1e-4;          ///< ngdqn.md §8 (Pascanu's mrtol)
  int solver_maxit = 30;              ///< ngdqn.md §8 (Pascanu's miters; CG presets use 50)
  double damping = 6.0;               ///< initial d (Pascanu's damp, ngdqn.md §4)
  bool adapt_damping = false;         ///< Levenberg-Marquardt rule of ngdqn.md §4
  double fisher_beta = 1.0;           ///< β of F = (β²/n) Jᵀ J (the paper drops it: 1)

  // DQN (Baselines).
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;
  ClipKind grad_clip = ClipKind::none;
  double grad_clip_norm = 10.0;
  /// Target network synced every this many environment steps; 1 means "no target network"
  /// (Baselines' way: the target equals the online network at every update). NGDQN uses 1.
  int target_update_every = 1;
};

/// The names the presets are known by: ngdqn-minresqlp, ngdqn-cg, dqn, dqn-target.
std::vector<std::string> preset_names();
/// The environments presets exist for: CartPole-v0, CartPole-v1, Acrobot-v1, LunarLander-v2.
std::vector<std::string> preset_envs();

/// The paper's selected configuration (ngdqn.md §5 and §7) for a preset on an environment.
/// Throws std::invalid_argument naming the known presets or environments.
Config make_preset(std::string_view preset, std::string_view env);

nlohmann::json to_json(const Config& c);
/// Reads every field; unknown keys, missing keys and wrong types throw std::invalid_argument
/// naming the field. The result is validated.
Config config_from_json(const nlohmann::json& j);

/// Applies `key=value` to c. The value is parsed for the field's type: numbers, true/false,
/// names of enumerations, lists of integers as "64,64" or "[64,64]". Unknown keys, malformed
/// values and out-of-range results throw std::invalid_argument.
void apply_override(Config& c, std::string_view assignment);

/// Throws std::invalid_argument listing every out-of-range or unknown value.
void validate(const Config& c);

/// The solver names an NGDQN run accepts.
std::vector<std::string> solver_names();

std::string_view to_string(Algorithm a);
std::string_view to_string(ExplorationKind e);
std::string_view to_string(DecayEvery d);
std::string_view to_string(LossKind l);
std::string_view to_string(ClipKind c);

/// Deterministic seed for the environment reset of an episode, from the run seed and the
/// episode index (so a resumed run sees the same start states).
std::uint64_t episode_seed(std::uint64_t run_seed, std::int64_t episode);

/// Derives an independent engine seed for a named stream (init, exploration, replay).
std::uint64_t stream_seed(std::uint64_t run_seed, std::uint64_t stream);

}  // namespace fisherkit::agent
