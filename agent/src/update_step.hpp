#pragma once
// One update of the Q-network from a minibatch of the replay memory: the interface the episode
// loop calls once per environment step (after the memory holds enough transitions), and the
// minibatch with its TD targets that both algorithms start from.
//
//   natural_gradient_step.hpp  NGDQN: squared TD loss, (F + d I) x = g, θ ← θ − α x, LM damping
//   dqn_step.hpp               DQN: Huber (or squared) TD loss, clipping, Adam, target network

#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/replay_memory.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/fisher/mlp.hpp"

#include "training_state.hpp"

#include <memory>

namespace fisherkit::agent {

class UpdateStep {
 public:
  virtual ~UpdateStep() = default;
  /// One update: samples a minibatch from s.memory with s.replay_rng, steps s.theta (and what the
  /// algorithm keeps: s.damping, s.adam, s.theta_target), decays s.learning_rate. Does not count
  /// the update (the loop does, from what it returns). Throws TrainingFault (via fault()) on a
  /// non-finite target, loss, gradient, step or parameter, naming s.updates and s.episodes.
  virtual UpdateStats update(TrainingState& s) = 0;
  /// The observer of natural-gradient updates (DQN's steps never call it).
  virtual void set_observer(UpdateObserver) {}
};

/// The natural-gradient step for Algorithm::ngdqn, the Adam step otherwise.
std::unique_ptr<UpdateStep> make_update_step(const Config& config, const fisher::Mlp& net);

/// A minibatch and its TD targets, its buffers reused from one update to the next.
class TdMinibatch {
 public:
  explicit TdMinibatch(const Config& config)
      : n_(config.batch_size),
        with_replacement_(config.sample_with_replacement),
        gamma_(config.gamma),
        targets_(config.batch_size) {}

  /// Samples the batch from s.memory with s.replay_rng and computes y = r + γ (1 − terminal)
  /// max_a Q(s', a; bootstrap); a non-finite target is a fault.
  void draw(TrainingState& s, const fisher::Mlp& net, const Eigen::VectorXd& bootstrap);

  const Batch& batch() const { return batch_; }
  const Eigen::VectorXd& targets() const { return targets_; }

 private:
  int n_;
  bool with_replacement_;
  double gamma_;
  Batch batch_;
  Eigen::VectorXd targets_;
  fisher::MlpWorkspace next_ws_;
};

}  // namespace fisherkit::agent
