#pragma once
// TD targets and the end-of-episode rule.

#include "fisherkit/agent/replay_memory.hpp"
#include "fisherkit/fisher/mlp.hpp"

namespace fisherkit::agent {

/// Whether a transition must not bootstrap: `terminated` never does; a time-limit end
/// (`truncated`) does not either unless bootstrap_on_truncated (the Gym and Baselines of the
/// paper's era stored a time-limit end as done).
constexpr bool is_terminal(bool terminated, bool truncated, bool bootstrap_on_truncated) {
  return terminated || (truncated && !bootstrap_on_truncated);
}

/// y_j = r_j for terminal transitions, r_j + γ max_a Q(s'_j, a; θ) otherwise, with θ the network
/// the targets bootstrap from (the online one for NGDQN, the target network for DQN).
/// `targets` must have batch.size() entries; ws is reused for the forward pass of next_states and
/// keeps a pointer to them afterwards, as Mlp::forward does.
void td_targets(const fisher::Mlp& net, const Eigen::VectorXd& theta, const Batch& batch,
                double gamma, fisher::MlpWorkspace& ws, Eigen::VectorXd& targets);
// ws keeps a pointer to batch.next_states (Mlp::forward): a temporary batch would leave it
// dangling, so it does not compile.
void td_targets(const fisher::Mlp&, const Eigen::VectorXd&, Batch&&, double, fisher::MlpWorkspace&,
                Eigen::VectorXd&) = delete;

}  // namespace fisherkit::agent
