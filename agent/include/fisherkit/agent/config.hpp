#pragma once
// The resolved configuration of one training run: every field needed to rerun it, a preset per
// (algorithm, environment) pair from the paper's selected configurations, command-line overrides
// by field name, and validation that reports everything wrong before anything runs.

#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/field_table.hpp"
#include "fisherkit/solvers/solve_method.hpp"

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

}  // namespace fisherkit::agent

namespace fisherkit::solvers {
template <>
struct EnumNames<agent::Algorithm> {
  static constexpr std::pair<agent::Algorithm, std::string_view> values[] = {
      {agent::Algorithm::ngdqn, "ngdqn"}, {agent::Algorithm::dqn, "dqn"}};
};
template <>
struct EnumNames<fisher::Init> {
  static constexpr std::pair<fisher::Init, std::string_view> values[] = {
      {fisher::Init::glorot, "glorot"}, {fisher::Init::normal, "normal"}};
};
template <>
struct EnumNames<agent::ExplorationKind> {
  static constexpr std::pair<agent::ExplorationKind, std::string_view> values[] = {
      {agent::ExplorationKind::multiplicative, "multiplicative"},
      {agent::ExplorationKind::linear, "linear"}};
};
template <>
struct EnumNames<agent::DecayEvery> {
  static constexpr std::pair<agent::DecayEvery, std::string_view> values[] = {
      {agent::DecayEvery::step, "step"}, {agent::DecayEvery::episode, "episode"}};
};
template <>
struct EnumNames<agent::LossKind> {
  static constexpr std::pair<agent::LossKind, std::string_view> values[] = {
      {agent::LossKind::squared, "squared"}, {agent::LossKind::huber, "huber"}};
};
template <>
struct EnumNames<agent::ClipKind> {
  static constexpr std::pair<agent::ClipKind, std::string_view> values[] = {
      {agent::ClipKind::none, "none"},
      {agent::ClipKind::per_tensor, "per-tensor"},
      {agent::ClipKind::global, "global"}};
};
}  // namespace fisherkit::solvers

namespace fisherkit::agent {

/// The most values (doubles or integers) one store of a run may hold: the replay memory, the
/// parameter vectors together (θ, the target network's, Adam's two moments), a minibatch's
/// activations, and an NGDQN solver's matrices (the explicit F and J, J, or the Gram J Jᵀ, as the
/// method needs). 2^31 doubles are 16 GiB: far beyond the paper's runs (LunarLander's largest
/// store, the explicit F of [256, 128], holds 1.3·10⁹), and small enough that a mistyped or corrupt
/// configuration is refused by validate() instead of asking the machine for what it cannot give.
inline constexpr std::int64_t kMaxStoreValues = std::int64_t{1} << 31;

/// Every field needed to rerun a training run. The defaults are the in-class initialisers; names,
/// ranges and documentation are the table in fields(), which config.json, `--set key=value`,
/// validation and `ngdqn config` all read.
struct Config {
  // Identity of the run.
  std::string preset = "ngdqn-minresqlp";
  std::string env = "CartPole-v0";
  std::uint64_t seed = 0;
  int episodes = 2000;

  Algorithm algorithm = Algorithm::ngdqn;

  // Q-network (ngdqn.md §5: CartPole [64], Acrobot [64, 64], LunarLander [256, 128]).
  std::vector<int> hidden_layers{64};
  std::string activation = "tanh";
  fisher::Init init = fisher::Init::glorot;

  // TD learning.
  double gamma = 1.0;
  bool bootstrap_on_truncated = false;
  LossKind loss = LossKind::squared;
  double huber_delta = 1.0;

  // Replay.
  int memory_size = 50000;
  int batch_size = 128;
  bool sample_with_replacement = true;
  int learning_starts = 0;

  // Exploration.
  ExplorationKind exploration = ExplorationKind::multiplicative;
  double epsilon_start = 1.0;
  double epsilon_decay = 0.995;
  double epsilon_final = 0.02;
  DecayEvery epsilon_decay_every = DecayEvery::step;
  double exploration_fraction = 0.01;

  // Step size.
  double learning_rate = 0.01;
  double learning_rate_decay = 7e-5;

  // Natural gradient (NGDQN).
  std::string solver = "minres-qlp";
  double solver_rtol = 1e-4;
  int solver_maxit = 30;
  double damping = 6.0;
  bool adapt_damping = false;
  double damping_max = 1e30;
  double fisher_beta = 1.0;

  // DQN (Baselines).
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;
  ClipKind grad_clip = ClipKind::none;
  double grad_clip_norm = 10.0;
  int target_update_every = 1;

  static constexpr auto fields() {
    using solvers::at_least, solvers::closed, solvers::closed_open, solvers::field,
        solvers::greater_than, solvers::open_closed;
    using K = solvers::KrylovSettings;
    using C = Config;
    return std::tuple{
        field("preset", &C::preset, "the preset the run started from (ngdqn-minresqlp, …)"),
        field("env", &C::env, "environment id, e.g. CartPole-v0"),
        field("seed", &C::seed, "run seed: initialisation, exploration, replay, resets"),
        field("episodes", &C::episodes, at_least(1), "episodes run by `train` (paper Table 1)"),
        field("algorithm", &C::algorithm, "optimiser: natural gradient (ngdqn) or Adam (dqn)"),
        field("hidden_layers", &C::hidden_layers, at_least(1),
              "hidden layer widths (at most 2^29 parameters: a run keeps 4 vectors of them, 2^31 "
              "values)"),
        field("activation", &C::activation, "hidden activation: tanh or relu (linear head)"),
        field("init", &C::init,
              "weight initialisation, biases zero: glorot (uniform, Lasagne's default) or normal "
              "(N(0, 1): the inversion study's paper regime, ngdqn.md §9)"),
        field("gamma", &C::gamma, closed(0, 1),
              "discount (Baselines' default, the paper's App. A)"),
        field("bootstrap_on_truncated", &C::bootstrap_on_truncated,
              "false: a time-limit end is terminal (Gym of the era)"),
        field("loss", &C::loss, "TD loss: squared (NGDQN) or huber (Baselines' DQN)"),
        field("huber_delta", &C::huber_delta, greater_than(0), "Huber loss threshold"),
        field("memory_size", &C::memory_size, at_least(1),
              "replay memory capacity (memory_size x (2 x observations + 3) values at most 2^31)"),
        field("batch_size", &C::batch_size, at_least(1),
              "minibatch size n (n x the units of all layers at most 2^31)"),
        field("sample_with_replacement", &C::sample_with_replacement,
              "uniform sampling with replacement (Baselines' replay_buffer.py; NGDQN's sampler "
              "was never published, so the same default serves both)"),
        field("learning_starts", &C::learning_starts, at_least(0),
              "updates begin once the memory holds max(learning_starts, batch_size) "
              "transitions (NGDQN: 0)"),
        field("exploration", &C::exploration,
              "epsilon schedule: the paper's multiplicative decay (NGDQN) or Baselines' "
              "linear ramp (DQN)"),
        field("epsilon_start", &C::epsilon_start, closed(0, 1), "initial epsilon"),
        field("epsilon_decay", &C::epsilon_decay, open_closed(0, 1),
              "multiplicative decay factor (paper App. A)"),
        field("epsilon_final", &C::epsilon_final, closed(0, 1),
              "floor (multiplicative) or end value (linear)"),
        field("epsilon_decay_every", &C::epsilon_decay_every,
              "granularity of the multiplicative decay (the first author's DQN: per step)"),
        field("exploration_fraction", &C::exploration_fraction, open_closed(0, 1),
              "linear schedule length as a fraction of episodes x max_episode_steps"),
        field("learning_rate", &C::learning_rate, greater_than(0), "step size alpha"),
        field("learning_rate_decay", &C::learning_rate_decay, closed_open(0, 1),
              "alpha <- alpha (1 - decay) after every update (paper §5: 7e-5 NGDQN; 0 DQN)"),
        field("solver", &C::solver,
              "the natural-gradient solve method (solvers' registry; what it forms at most 2^31 "
              "values: the explicit F, J, or J J^T)"),
        field("solver_rtol", &C::solver_rtol, K::rtol_range, K::rtol_doc),
        field("solver_maxit", &C::solver_maxit, K::maxit_range, K::maxit_doc),
        field("damping", &C::damping, at_least(0), "initial damping d (Pascanu's damp)"),
        field("adapt_damping", &C::adapt_damping, "Levenberg-Marquardt rule of ngdqn.md §4"),
        field("damping_max", &C::damping_max, greater_than(0),
              "ceiling of the adapted damping (natSGD has none, and d then overflows once steps "
              "stop changing the loss; past 1e30 a step no longer moves the parameters)"),
        field("fisher_beta", &C::fisher_beta, greater_than(0),
              "beta of F = (beta^2/n) J^T J (the paper drops it: 1)"),
        field("adam_beta1", &C::adam_beta1, closed_open(0, 1), "Adam's beta1"),
        field("adam_beta2", &C::adam_beta2, closed_open(0, 1), "Adam's beta2"),
        field("adam_epsilon", &C::adam_epsilon, greater_than(0), "Adam's epsilon"),
        field("grad_clip", &C::grad_clip,
              "gradient clipping: none, per-tensor (Baselines' clip_by_norm per variable) or "
              "global"),
        field("grad_clip_norm", &C::grad_clip_norm, greater_than(0), "clipping norm"),
        field("target_update_every", &C::target_update_every, at_least(1),
              "target network synced every this many steps; 1: no target network (NGDQN)"),
    };
  }

  /// The Krylov settings of the natural-gradient solve.
  solvers::KrylovSettings krylov() const { return {solver_rtol, solver_maxit}; }
};

/// One line per field: name, default, range and documentation (`ngdqn config --fields`).
std::string describe_config_fields();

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

/// Throws std::invalid_argument listing every out-of-range or unknown value, and every store of
/// the run that would hold more than kMaxStoreValues values (named by the field that sizes it:
/// memory_size, hidden_layers, batch_size, solver).
void validate(const Config& c);

/// The solver names an NGDQN run accepts: every registered method.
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
