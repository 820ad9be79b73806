#pragma once
// The NGDQN / DQN training loop as a library: construct from a resolved Config, run episode by
// episode (or all at once), observe every natural-gradient update, checkpoint and resume.
//
// One environment step (EpisodeLoop in agent/src/episode_loop.cpp):  ε-greedy action →
// env.step_into → store (s, a, r, s', terminal) → one update once the memory holds
// max(learning_starts, batch_size) transitions → (DQN) target sync.
// One NGDQN update (NaturalGradientStep in agent/src/natural_gradient_step.cpp):
//   batch ← uniform sample;  y = r + γ (1 − terminal) max_a Q(s', a; θ);
//   g = ∇θ (1/n) Σ (Q(s_j, a_j; θ) − y_j)²;  F = (β²/n) JᵀJ over all actions' outputs;
//   solve (F + d I) x = g;  observer(…);  θ ← θ − α x;  d ← LM(d, ρ) if adapting;  α ← α (1 −
//   decay).
// One DQN update (DqnStep in agent/src/dqn_step.cpp): the same targets from the target network,
// Huber loss, clipped g, Adam.

#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/episode_log.hpp"
#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::agent {

/// Everything a natural-gradient update knows, handed to the observer BEFORE θ is stepped.
/// References are valid during the call only.
struct UpdateView {
  std::int64_t update;   ///< 0-based index over the run's updates
  std::int64_t episode;  ///< 0-based episode the update happened in
  const fisher::Mlp& net;
  const Eigen::VectorXd& theta;    ///< θ before the step
  const Eigen::MatrixXd& states;   ///< n × inputs
  const Eigen::VectorXi& actions;  ///< n
  const Eigen::VectorXd& targets;  ///< n, the TD targets y
  const Eigen::VectorXd& grad;     ///< g = ∂L/∂θ (fisher::td_loss_and_gradient)
  double loss;                     ///< L at θ
  double damping;                  ///< the d of this solve
  double learning_rate;            ///< the α this step uses
  double fisher_beta;
  const solvers::SolveResult& solve;  ///< the live solver's result; the step is θ − α solve.x
  std::string_view stepper;           ///< the live solver's name, e.g. "minres-qlp"
  const fisher::FisherOperator& fisher;  ///< F of this batch at θ
};
using UpdateObserver = std::function<void(const UpdateView&)>;
using EpisodeObserver = std::function<void(const EpisodeRecord&)>;

/// A non-finite parameter, loss, gradient or step: training cannot continue.
class TrainingFault : public std::runtime_error {
 public:
  TrainingFault(const std::string& what, std::int64_t update, std::int64_t episode);
  std::int64_t update() const { return update_; }
  std::int64_t episode() const { return episode_; }

 private:
  std::int64_t update_, episode_;
};

/// Means over the run's updates so far (wall time, steady clock).
struct UpdateTiming {
  std::int64_t updates = 0;
  double mean_update_seconds = 0;  ///< whole update: sample, targets, gradient, solve/Adam, step
  double mean_solve_seconds = 0;   ///< NGDQN: the inner solve alone; DQN: the Adam step alone
  double mean_solver_iterations = 0;
};

class Trainer {
 public:
  /// Validates the config, creates the environment (std::invalid_argument for an unknown id or
  /// an environment without discrete actions), the network (θ from the config's seed) and state.
  explicit Trainer(Config config);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  const Config& config() const;
  /// Called at every natural-gradient update, before θ is stepped (DQN's Adam updates do not
  /// call it). The view's FisherOperator is the one the stepper solved with (built on the TD
  /// loss's forward pass); observing a run does not change it, bit for bit.
  void set_update_observer(UpdateObserver observer);
  void set_episode_observer(EpisodeObserver observer);

  /// Runs one episode and returns its record (also kept in history()). Throws TrainingFault.
  EpisodeRecord run_episode();
  /// Runs episodes until episodes_done() == episodes.
  void run(std::int64_t episodes);
  /// Runs until episodes_done() == config().episodes.
  void run() { run(config().episodes); }

  /// Step by step: run_episode() is begin_episode(), step() until it returns true, then
  /// end_episode() (and it finishes an episode begun this way). begin_episode() resets the
  /// environment for episode episodes_done(); step() takes one environment step and, once the
  /// memory holds enough transitions, one update, and returns true when that step ended the
  /// episode; end_episode() records the finished episode (history, best-100, the episode
  /// observer) and returns its record. Calls out of this order throw std::logic_error, and so
  /// does save_checkpoint() inside an episode (a checkpoint holds whole episodes);
  /// load_checkpoint() drops a running episode. step() throws TrainingFault.
  void begin_episode();
  bool step();
  EpisodeRecord end_episode();
  /// Between begin_episode() and end_episode().
  bool in_episode() const;

  std::int64_t episodes_done() const;
  std::int64_t total_steps() const;
  std::int64_t updates() const;
  const std::vector<EpisodeRecord>& history() const;
  /// Best 100-episode average so far (nullopt before 100 episodes).
  std::optional<double> best_100() const;
  UpdateTiming timing() const;

  const fisher::Mlp& network() const;
  const Eigen::VectorXd& parameters() const;
  double epsilon() const;
  double learning_rate() const;
  double damping() const;
  /// Wall time of the run, including earlier sessions restored from a checkpoint.
  double wall_seconds() const;

  /// Writes the whole state (network, target, optimiser, replay memory, engines, schedules,
  /// counters, the episodes so far) to `path` atomically (a temporary file renamed over it).
  /// std::logic_error inside an episode (see begin_episode()).
  void save_checkpoint(const std::string& path) const;
  /// Restores a state saved by a Trainer of the same configuration. Otherwise std::runtime_error
  /// naming the file and the problem: missing, truncated, other version, other configuration, or
  /// corrupt (an embedded configuration that does not parse or validate, a length or count beyond
  /// the file's end, a negative counter, replay transitions this environment could not have
  /// produced), and the Trainer is unchanged. A corrupt length is refused before it sizes any
  /// allocation.
  void load_checkpoint(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fisherkit::agent
