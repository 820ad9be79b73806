#pragma once
// Baselines' Huber loss and gradient clipping.

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace fisherkit::agent {

/// huber(e) = e²/2 for |e| ≤ δ, δ(|e| − δ/2) otherwise (Baselines' huber_loss, δ = 1).
double huber(double e, double delta = 1.0);
/// d huber / d e: e clipped to [−δ, δ].
double huber_derivative(double e, double delta = 1.0);

/// DQN's per-residual TD losses, for fisher::td_loss_and_gradient's general form:
/// L = (1/n) Σ ℓ(r_j) with the output weights ℓ'(r_j) / n.
struct HuberResidualLoss {
  double delta = 1.0;
  double value(double r) const { return huber(r, delta); }
  double derivative(double r) const { return huber_derivative(r, delta); }
};
/// ℓ(r) = r², ℓ'(r) = 2r (DQN with loss = squared).
struct SquaredResidualLoss {
  double value(double r) const { return r * r; }
  double derivative(double r) const { return 2.0 * r; }
};

/// Scales g so its Euclidean norm is at most max_norm (tf.clip_by_global_norm with one tensor).
/// Returns the norm before clipping.
double clip_global_norm(Eigen::Ref<Eigen::VectorXd> g, double max_norm);

/// Clips each segment [offset, offset + length) of g on its own (tf.clip_by_norm per variable,
/// Baselines' minimize_and_clip). Segments must lie inside g.
void clip_per_tensor(Eigen::Ref<Eigen::VectorXd> g,
                     const std::vector<std::pair<Eigen::Index, Eigen::Index>>& segments,
                     double max_norm);

/// The parameter tensors of an MLP laid out as the fisher library does (per layer: weights
/// outputs × inputs, then biases), as (offset, length) pairs. layers = {inputs, hidden…, outputs}.
std::vector<std::pair<Eigen::Index, Eigen::Index>> mlp_tensor_segments(
    const std::vector<int>& layers);

}  // namespace fisherkit::agent
