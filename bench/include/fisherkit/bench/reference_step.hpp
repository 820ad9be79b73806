#pragma once
// The exact reference step x* = (F + d I)⁻¹ g and the spectrum of F, at any network size.
//
// F = s JᵀJ (s = β²/n, J the n·k × p output Jacobian) has rank at most m = n·k, which is 256–512
// for the paper's batches while p runs to 35,716 (LunarLander). So the reference works in J's row
// space, with the m × m Gram matrix G = J Jᵀ = U diag(μ) Uᵀ (Eigen's SelfAdjointEigenSolver):
// - F's spectrum: F (Jᵀ u_i) = s Jᵀ G u_i = s μ_i (Jᵀ u_i), so F's nonzero eigenvalues are the
//   s μ_i and the other p − m are zero; λmax = s max μ.
// - The step, by the Woodbury identity
//     (d I + s JᵀJ)⁻¹ = (1/d) (I − Jᵀ ((d/s) I + J Jᵀ)⁻¹ J) = (1/d) (I − s Jᵀ (s G + d I)⁻¹ J),
//   with (s G + d I)⁻¹ = U diag(1/(s μ_i + d)) Uᵀ:
//     x* = (g − s Jᵀ U diag(1/(s μ_i + d)) Uᵀ J g) / d.
//   No μ is ever divided by, so a rank-deficient G (dead ReLUs, repeated states) needs no cutoff.
// The subtraction cancels along the large eigenvalues (the component along s μ keeps a fraction
// d/(s μ + d) of g's), losing about log10(λmax/d) digits; steps of iterative refinement with the
// explicit J, x += (F + d I)⁻¹ (g − (F + d I) x), bring them back.
//
// Cross-check: where p is small enough to afford it (p ≤ cross_check_max_params) the reference
// also forms the explicit p × p F from the same J and solves through its symmetric
// eigendecomposition, x = V diag(1/(λ_i + d)) Vᵀ g — the study's reference before it scaled up —
// so every small-network run measures how far the two exact references are apart.
//
// J is formed explicitly (m × p, 146 MB at LunarLander) rather than taken through the layer-wise
// Gram: the reference must not share the path of the woodbury method it judges.

#include "fisherkit/bench/fisher_system.hpp"

#include <fisherkit/solvers/solve_result.hpp>

#include <Eigen/Core>

#include <optional>
#include <string>

namespace fisherkit::bench {

struct ReferenceOptions {
  /// The p × p eigendecomposition cross-check runs for p up to this many parameters (0: never):
  /// CartPole's 450 by default. Its cost grows as p³ — at Acrobot's p = 4,803 it took about ten
  /// minutes on this project's 2-core machine under load, more than a default study can spend —
  /// and its memory as p²; a larger limit turns it on (see plan_cross_check for when it runs).
  Eigen::Index cross_check_max_params = 2000;
  /// Steps of iterative refinement of the Gram step, each one J v and one Jᵀ u with the explicit J.
  int refinement_steps = 1;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const ReferenceOptions& options);

/// The p × p eigendecomposition's view of the same system.
struct CrossCheck {
  Eigen::VectorXd x;      ///< V diag(1/(λ + d)) Vᵀ g
  double lambda_max = 0;  ///< the largest eigenvalue of the explicit F
};

struct ReferenceStep {
  /// solved_rtol, or non_finite / breakdown when J, g or an eigendecomposition failed; then x and
  /// every eigenvalue are NaN and `message` says why.
  solvers::Status status = solvers::Status::solved_rtol;
  std::string message;
  Eigen::VectorXd x;            ///< (F + d I)⁻¹ g from the Gram matrix
  Eigen::VectorXd eigenvalues;  ///< of F, ascending, all p of them (p − m exact zeros if p > m)
  double lambda_max = 0;
  double lambda_min = 0;
  std::optional<CrossCheck> cross_check;  ///< set when p ≤ cross_check_max_params
  /// The explicit F (p × p) when the cross-check formed it, else empty: residuals then go
  /// through the matrix-free products (see study_residual).
  Eigen::MatrixXd fisher;
  bool ok() const { return status == solvers::Status::solved_rtol; }
};

/// The Gram reference of (s JᵀJ + d I) x = g for an explicit J (m × p), s > 0, d > 0; no
/// cross-check. Throws std::invalid_argument on misuse (sizes, s or d not finite and > 0).
ReferenceStep gram_reference(const Eigen::MatrixXd& jac, double scale, const Eigen::VectorXd& g,
                             double damping, int refinement_steps = 1);

/// The p × p eigendecomposition of the explicit F and its step; nullopt with `message` set when
/// F is not finite or the eigenvalue iteration failed.
std::optional<CrossCheck> eigen_reference(const Eigen::MatrixXd& fisher, const Eigen::VectorXd& g,
                                          double damping, std::string& message);

/// The reference of one update's system: the Gram step and, where p allows, the cross-check.
ReferenceStep reference_step(const FisherSystem& system, const ReferenceOptions& options = {});

/// ‖(F + d I) x − g‖ / ‖g‖ as the study reports it: with the reference's explicit F where it was
/// formed (bit for bit the residual of the p × p study), else through one matrix-free F x.
double study_residual(const FisherSystem& system, const ReferenceStep& reference,
                      const Eigen::VectorXd& x);

/// ‖x − y‖ / ‖y‖ (NaN when y = 0 or either is non-finite): how far two references are apart.
double relative_difference(const Eigen::VectorXd& x, const Eigen::VectorXd& y);

}  // namespace fisherkit::bench
