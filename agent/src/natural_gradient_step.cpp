#include "natural_gradient_step.hpp"

#include "fisherkit/agent/damping.hpp"

#include <cmath>
#include <string>

namespace fisherkit::agent {

NaturalGradientStep::NaturalGradientStep(const Config& config, const fisher::Mlp& net)
    : net_(net),
      beta_(config.fisher_beta),
      adapt_damping_(config.adapt_damping),
      lm_{.max = config.damping_max},
      learning_rate_decay_(config.learning_rate_decay),
      solver_(
          NaturalGradientSolverOptions{config.solver, {config.solver_rtol, config.solver_maxit}}),
      minibatch_(config),
      grad_(net.num_params()) {}

UpdateStats NaturalGradientStep::update(TrainingState& s) {
  const auto t0 = Clock::now();
  minibatch_.draw(s, net_, s.theta);
  const Batch& batch = minibatch_.batch();
  const Eigen::VectorXd& targets = minibatch_.targets();
  const double loss = fisher::td_loss_and_gradient(net_, s.theta, batch.states, batch.actions,
                                                   targets, grad_, td_ws_);
  if (!std::isfinite(loss)) fault(s, "non-finite TD loss");
  if (!grad_.allFinite()) fault(s, "non-finite TD-loss gradient");
  // td_ws_.net now holds the forward pass at (θ, batch.states): F is built on it once and follows
  // it from update to update (θ and the batch change in place).
  if (!fisher_ || &fisher_->theta() != &s.theta) fisher_.emplace(net_, s.theta, td_ws_.net, beta_);

  const auto ts = Clock::now();
  // g = Jᵀ vec(W) with W the TD loss's output weights, which the exact low-rank step uses.
  solver_.solve(*fisher_, grad_, td_ws_.output_weights, s.damping, solve_result_);
  const double solve_seconds = seconds_since(ts);
  const Eigen::VectorXd& x = solve_result_.x;
  if (x.size() != s.theta.size() || !x.allFinite())
    fault(s, "the " + solver_.method() + " solver returned a non-finite step (status " +
                 std::string(solvers::to_string(solve_result_.status)) + ": " +
                 solve_result_.message + ")");

  if (observer_) {
    const UpdateView view{s.updates,
                          s.episodes,
                          net_,
                          s.theta,
                          batch.states,
                          batch.actions,
                          targets,
                          grad_,
                          loss,
                          s.damping,
                          s.learning_rate,
                          beta_,
                          solve_result_,
                          solver_.method(),
                          *fisher_};
    observer_(view);
  }

  const double g_dot_x = adapt_damping_ ? grad_.dot(x) : 0.0;
  s.theta.noalias() -= s.learning_rate * x;
  if (!s.theta.allFinite()) fault(s, "non-finite parameters after the step");
  if (adapt_damping_) {
    const double loss_new =
        fisher::td_loss(net_, s.theta, batch.states, batch.actions, targets, td_ws_);
    if (!std::isfinite(loss_new)) fault(s, "non-finite TD loss after the step");
    s.damping = lm_update_damping(s.damping, lm_rho(loss, loss_new, s.learning_rate, g_dot_x), lm_);
  }
  s.learning_rate *= 1.0 - learning_rate_decay_;
  return {seconds_since(t0), solve_seconds, solve_result_.stats.iterations};
}

}  // namespace fisherkit::agent
