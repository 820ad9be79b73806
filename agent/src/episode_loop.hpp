#pragma once
// The episode and step loop (agent/README.md, "What one step does"): ε-greedy action (ties in
// argmax go to the first action) → env.step_into → store (s, a, r, s', terminal) → once the memory
// holds max(learning_starts, batch_size) transitions, one update (update_step.hpp). Episodes
// reset from (seed, episode index); each finished episode becomes an EpisodeRecord.

#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/episode_log.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/envs/env.hpp"
#include "fisherkit/fisher/mlp.hpp"

#include "training_state.hpp"
#include "update_step.hpp"

#include <memory>

namespace fisherkit::agent {

class EpisodeLoop {
 public:
  /// Validates the config, creates the environment, the network (θ from the config's seed), the
  /// state and the update step.
  explicit EpisodeLoop(Config config);

  const Config& config() const { return cfg_; }
  const fisher::Mlp& network() const { return net_; }
  TrainingState& state() { return state_; }
  const TrainingState& state() const { return state_; }
  std::optional<double> best_100() const { return best_.best(); }

  void set_update_observer(UpdateObserver observer) { update_->set_observer(std::move(observer)); }
  void set_episode_observer(EpisodeObserver observer) { episode_observer_ = std::move(observer); }

  /// Resets the environment for episode state().episodes (std::logic_error inside an episode).
  void begin_episode();
  /// One environment step and, once the memory holds enough, one update; true when the step
  /// ended the episode (std::logic_error outside an episode or after its last step).
  bool step();
  /// Records the finished episode (history, best-100, observer) and returns its record
  /// (std::logic_error before the episode's last step).
  EpisodeRecord end_episode();
  /// What has begun and not been ended.
  bool in_episode() const { return phase_ != Phase::idle; }
  /// Runs the current episode (a new one when none is running) to its end and records it.
  EpisodeRecord run_episode();

  /// After the state was replaced (a checkpoint): any running episode is dropped and the
  /// best-100 window rebuilt from the history.
  void state_restored();

 private:
  enum class Phase { idle, running, ended };
  int act();

  Config cfg_;
  std::unique_ptr<envs::Env> env_;
  fisher::Mlp net_;
  int inputs_, actions_;
  int learning_start_;  ///< updates once the memory holds this many transitions
  TrainingState state_;
  std::unique_ptr<UpdateStep> update_;
  BestWindowAverage best_{100};
  EpisodeObserver episode_observer_;

  // The running episode.
  Phase phase_ = Phase::idle;
  Eigen::VectorXd s_, s2_;
  envs::StepResult step_result_;
  Eigen::MatrixXd state_row_;  ///< s as a 1 × inputs batch for the greedy action
  fisher::MlpWorkspace act_ws_;
  double ret_ = 0;
  int steps_ = 0;
  std::int64_t ep_updates_ = 0;
  double ep_iterations_ = 0, ep_solve_seconds_ = 0;
};

}  // namespace fisherkit::agent
