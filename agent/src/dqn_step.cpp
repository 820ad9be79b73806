#include "dqn_step.hpp"

#include "fisherkit/agent/huber.hpp"

#include <cmath>

namespace fisherkit::agent {

DqnStep::DqnStep(const Config& config, const fisher::Mlp& net)
    : net_(net),
      loss_(config.loss),
      huber_delta_(config.huber_delta),
      clip_(config.grad_clip),
      clip_norm_(config.grad_clip_norm),
      learning_rate_decay_(config.learning_rate_decay),
      target_update_every_(config.target_update_every),
      separate_target_(config.target_update_every > 1),
      segments_(mlp_tensor_segments(net.spec().layers)),
      minibatch_(config),
      grad_(net.num_params()) {}

UpdateStats DqnStep::update(TrainingState& s) {
  const auto t0 = Clock::now();
  minibatch_.draw(s, net_, separate_target_ ? s.theta_target : s.theta);
  const Batch& batch = minibatch_.batch();
  const double loss = loss_ == LossKind::huber
                          ? fisher::td_loss_and_gradient(
                                net_, s.theta, batch.states, batch.actions, minibatch_.targets(),
                                HuberResidualLoss{huber_delta_}, grad_, td_ws_)
                          : fisher::td_loss_and_gradient(net_, s.theta, batch.states, batch.actions,
                                                         minibatch_.targets(),
                                                         SquaredResidualLoss{}, grad_, td_ws_);
  if (!std::isfinite(loss)) fault(s, "non-finite TD loss");
  if (!grad_.allFinite()) fault(s, "non-finite TD-loss gradient");
  if (clip_ == ClipKind::per_tensor)
    clip_per_tensor(grad_, segments_, clip_norm_);
  else if (clip_ == ClipKind::global)
    clip_global_norm(grad_, clip_norm_);
  const auto ts = Clock::now();
  s.adam->step(s.theta, grad_, s.learning_rate);
  const double step_seconds = seconds_since(ts);
  if (!s.theta.allFinite()) fault(s, "non-finite parameters after the Adam step");
  s.learning_rate *= 1.0 - learning_rate_decay_;
  const UpdateStats stats{seconds_since(t0), step_seconds, 0};
  // The environment step that made this update has been counted in s.steps.
  if (separate_target_ && s.steps % target_update_every_ == 0) s.theta_target = s.theta;
  return stats;
}

}  // namespace fisherkit::agent
