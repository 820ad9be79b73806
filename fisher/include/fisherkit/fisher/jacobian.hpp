#pragma once
// The output Jacobian of an MLP over a batch, explicitly or through its Gram matrix.
//
// J is n·k × p (n samples, k outputs, p parameters). Row order is sample-major, then output:
// row i·k + a is ∂Q(s_i)_a / ∂θ. Columns follow θ's layout (see mlp.hpp).

#include "fisherkit/fisher/mlp.hpp"

namespace fisherkit::fisher {

/// J at the (θ, S) of the last forward pass into ws (uses ws.output_seed; overwrites it).
void output_jacobian(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, Matrix& jac);

/// J Jᵀ (n·k × n·k, rows and columns in J's order) computed layer by layer, never forming J.
/// For dense layer l the Jacobian block of sample i, output a is δ_{ia} ⊗ [h_i; 1], so
///   (J Jᵀ)_{(i,a),(i',a')} = Σ_l (δ_{ia}ᵀ δ_{i'a'}) (h_iᵀ h_{i'} + 1),
/// which is Σ_l (Δ_l Δ_lᵀ) ∘ (H_l H_lᵀ + 1) with the n × n factor tiled over output pairs.
void jacobian_gram(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, Matrix& gram);

/// Explicit F = (β²/n) JᵀJ (p × p) from an explicit J of a batch of n samples.
Matrix fisher_from_jacobian(const Matrix& jac, Eigen::Index batch_size, double beta = 1.0);

}  // namespace fisherkit::fisher
