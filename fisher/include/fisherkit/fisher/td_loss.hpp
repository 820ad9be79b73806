#pragma once
// The TD loss the agent minimises and its gradient (ngdqn.md §2):
//   L = (1/n) Σ_j (Q(s_j, a_j) − y_j)²,   g = ∂L/∂θ = (2/n) Σ_j (Q(s_j, a_j) − y_j) ∂Q(s_j,
//   a_j)/∂θ,
// flowing only through the taken actions; the targets y are constants (semi-gradient).

#include "fisherkit/fisher/mlp.hpp"

namespace fisherkit::fisher {

using ConstIndexRef = Eigen::Ref<const Eigen::VectorXi>;

/// Scratch space of the TD loss (the forward pass and the output weights), reused across calls.
struct TdLossWorkspace {
  MlpWorkspace net;
  Matrix output_weights;
};

/// L at (θ, S); validates the shapes, the action range and finiteness of the targets.
double td_loss(const Mlp& net, ConstVectorRef theta, const Matrix& states,
               const ConstIndexRef& actions, ConstVectorRef targets, TdLossWorkspace& ws);

/// L and g (written to grad, size p) at (θ, S). ws.net holds the forward pass at (θ, S) after.
double td_loss_and_gradient(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                            const ConstIndexRef& actions, ConstVectorRef targets, VectorRef grad,
                            TdLossWorkspace& ws);

}  // namespace fisherkit::fisher
