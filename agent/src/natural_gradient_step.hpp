#pragma once
// One NGDQN update (agent/README.md, "What one step does"):
//   batch ← uniform sample;  y = r + γ (1 − terminal) max_a Q(s', a; θ);
//   L, g = fisher::td_loss_and_gradient;  F = (β²/n) JᵀJ on the TD loss's forward pass;
//   solve (F + d I) x = g;  observer(…);  θ ← θ − α x;  d ← LM(d, ρ) if adapting;
//   α ← α (1 − decay).

#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/damping.hpp"
#include "fisherkit/agent/natural_gradient_solver.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/td_loss.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include "update_step.hpp"

#include <optional>

namespace fisherkit::agent {

class NaturalGradientStep final : public UpdateStep {
 public:
  NaturalGradientStep(const Config& config, const fisher::Mlp& net);
  UpdateStats update(TrainingState& s) override;
  void set_observer(UpdateObserver observer) override { observer_ = std::move(observer); }

 private:
  const fisher::Mlp& net_;
  double beta_;
  bool adapt_damping_;
  LmDampingOptions lm_;
  double learning_rate_decay_;
  NaturalGradientSolver solver_;
  UpdateObserver observer_;

  // Reused from one update to the next: nothing below reallocates once the first has run.
  TdMinibatch minibatch_;
  Eigen::VectorXd grad_;
  fisher::TdLossWorkspace td_ws_;
  solvers::SolveResult solve_result_;
  // F on td_ws_.net, i.e. on the forward pass of the TD loss at (θ, batch): every method, and the
  // observer, use it without a forward pass of their own.
  std::optional<fisher::FisherOperator> fisher_;
};

}  // namespace fisherkit::agent
