#pragma once
// What the layer structure of F = (β²/n) Σ_i J_iᵀ J_i gives without forming J: its diagonal (for
// Jacobi preconditioning) and the K-FAC factors of its layer blocks (Martens & Grosse 2015).
//
// For dense layer l with input h_i of sample i and output sensitivities δ_{ia} = ∂Q_{ia}/∂z_l
// (the seeds of Mlp::backpropagate_outputs), the Jacobian row of (i, a) restricted to the layer
// is vec(δ_{ia} h̄_iᵀ) = h̄_i ⊗ δ_{ia}, h̄_i = [h_i; 1] (the 1 for the bias), over the layer's
// out × (in + 1) matrix [W b] in column-major order. Hence
//   diag:  F[W(o, m)] = (β²/n) Σ_i (Σ_a δ_{ia}(o)²) h_i(m)²,   F[b(o)] = (β²/n) Σ_i Σ_a δ_{ia}(o)²
//          — one GEMM over samples after summing the squared seeds over outputs;
//   block: F_l = (β²/n) Σ_i (h̄_i h̄_iᵀ) ⊗ (Σ_a δ_{ia} δ_{ia}ᵀ) ≈ A_l ⊗ G_l with
//          A_l = (1/n) Σ_i h̄_i h̄_iᵀ,   G_l = (β²/n) Σ_i Σ_a δ_{ia} δ_{ia}ᵀ,
//          K-FAC's assumption that the two per-sample factors are independent (E[X ⊗ Y] ≈ E[X] ⊗
//          E[Y], the expectation being (1/n) Σ_i). The outputs are summed, not averaged, in G
//          because F is the Gauss-Newton matrix of all k outputs (Σ_a J_{ia}ᵀ J_{ia}); the β²
//          goes with G as the scale of the output sensitivities. Where Σ_a δ_{ia} δ_{ia}ᵀ does not
//          depend on i — the output layer, where it is I_k, and so every layer of a network with
//          no hidden layer — the model is exact: F_l = A_l ⊗ G_l.

#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/system_source.hpp"

#include <vector>

namespace fisherkit::fisher {

/// diag(F) at the (θ, S) of the last forward pass into ws (overwrites ws.output_seed).
void fisher_diagonal(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, double beta,
                     Vector& diagonal);

/// One solvers::KroneckerBlock per dense layer, in layer order: a = A_l ((in + 1)², the bias
/// last), g = G_l (out²), and index mapping the layer's [W b] (column-major) into θ's layout —
/// W row-major at weight_offset(l), b at bias_offset(l). Overwrites ws.output_seed; the blocks'
/// storage is reused.
void kfac_factors(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, double beta,
                  std::vector<solvers::KroneckerBlock>& blocks);

}  // namespace fisherkit::fisher
