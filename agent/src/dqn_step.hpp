#pragma once
// One DQN update (Baselines' deepq; agent/README.md, "What one step does"):
//   batch ← uniform sample;  y from the target network (θ itself when target_update_every is 1);
//   L, g = fisher::td_loss_and_gradient with Huber (δ) or squared residuals;  g clipped per tensor
//   or globally;  Adam (TensorFlow 1's);  α ← α (1 − decay);  the target network copies θ every
//   target_update_every environment steps.

#include "fisherkit/agent/config.hpp"
#include "fisherkit/fisher/td_loss.hpp"

#include "update_step.hpp"

#include <utility>
#include <vector>

namespace fisherkit::agent {

class DqnStep final : public UpdateStep {
 public:
  DqnStep(const Config& config, const fisher::Mlp& net);
  UpdateStats update(TrainingState& s) override;

 private:
  const fisher::Mlp& net_;
  LossKind loss_;
  double huber_delta_;
  ClipKind clip_;
  double clip_norm_;
  double learning_rate_decay_;
  int target_update_every_;
  bool separate_target_;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> segments_;

  TdMinibatch minibatch_;
  Eigen::VectorXd grad_;
  fisher::TdLossWorkspace td_ws_;
};

}  // namespace fisherkit::agent
