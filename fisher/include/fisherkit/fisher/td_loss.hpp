#pragma once
// The TD loss the agent minimises and its gradient (ngdqn.md §2):
//   L = (1/n) Σ_j (Q(s_j, a_j) − y_j)²,   g = ∂L/∂θ = (2/n) Σ_j (Q(s_j, a_j) − y_j) ∂Q(s_j,
//   a_j)/∂θ,
// flowing only through the taken actions; the targets y are constants (semi-gradient). The
// general form takes any per-residual loss ℓ (DQN's Huber loss) in place of the square.

#include "fisherkit/fisher/mlp.hpp"

#include <concepts>

namespace fisherkit::fisher {

using ConstIndexRef = Eigen::Ref<const Eigen::VectorXi>;

/// Scratch space of the TD loss (the forward pass, the residuals and the output weights), reused
/// across calls.
struct TdLossWorkspace {
  MlpWorkspace net;
  Vector residuals;
  Matrix output_weights;
};

/// The residuals r_j = Q(s_j, a_j) − y_j at (θ, S), written to ws.residuals and returned; validates
/// the shapes, the action range and finiteness of the targets. ws.net holds the forward pass at
/// (θ, S) after (and keeps a pointer to S, as Mlp::forward does).
const Vector& td_residuals(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                           const ConstIndexRef& actions, ConstVectorRef targets,
                           TdLossWorkspace& ws);

/// L at (θ, S); validates the shapes, the action range and finiteness of the targets.
double td_loss(const Mlp& net, ConstVectorRef theta, const Matrix& states,
               const ConstIndexRef& actions, ConstVectorRef targets, TdLossWorkspace& ws);

/// L and g (written to grad, size p) at (θ, S). ws.net holds the forward pass at (θ, S) after.
double td_loss_and_gradient(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                            const ConstIndexRef& actions, ConstVectorRef targets, VectorRef grad,
                            TdLossWorkspace& ws);

/// A per-residual loss for the general form below: value(r) = ℓ(r), derivative(r) = ℓ'(r).
template <class L>
concept ResidualLoss = requires(const L& loss, double r) {
  { loss.value(r) } -> std::convertible_to<double>;
  { loss.derivative(r) } -> std::convertible_to<double>;
};

/// The general form: L = (1/n) Σ_j ℓ(r_j) and g = (1/n) Σ_j ℓ'(r_j) ∂Q(s_j, a_j)/∂θ (written to
/// grad) with the residuals of td_residuals, summed in sample order (the output weights are
/// ℓ'(r_j) / n). ws.net holds the forward pass at (θ, S) after.
template <ResidualLoss Loss>
double td_loss_and_gradient(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                            const ConstIndexRef& actions, ConstVectorRef targets, const Loss& loss,
                            VectorRef grad, TdLossWorkspace& ws) {
  const Vector& r = td_residuals(net, theta, states, actions, targets, ws);
  const Eigen::Index n = states.rows();
  const double nd = static_cast<double>(n);
  ws.output_weights.setZero(n, net.outputs());
  double sum = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    sum += loss.value(r[j]);
    ws.output_weights(j, actions[j]) = loss.derivative(r[j]) / nd;
  }
  net.vjp(theta, ws.output_weights, ws.net, grad);
  return sum / nd;
}

// ws.net keeps a pointer to S (see Mlp::forward): temporaries would dangle.
const Vector& td_residuals(const Mlp&, ConstVectorRef, Matrix&&, const ConstIndexRef&,
                           ConstVectorRef, TdLossWorkspace&) = delete;
double td_loss(const Mlp&, ConstVectorRef, Matrix&&, const ConstIndexRef&, ConstVectorRef,
               TdLossWorkspace&) = delete;
double td_loss_and_gradient(const Mlp&, ConstVectorRef, Matrix&&, const ConstIndexRef&,
                            ConstVectorRef, VectorRef, TdLossWorkspace&) = delete;
template <ResidualLoss Loss>
double td_loss_and_gradient(const Mlp&, ConstVectorRef, Matrix&&, const ConstIndexRef&,
                            ConstVectorRef, const Loss&, VectorRef, TdLossWorkspace&) = delete;

}  // namespace fisherkit::fisher
