#pragma once
// The inversion study of the paper (§6.2) at one update: the same (F + d I) x = g solved by every
// method, each step compared with an exact reference step, and λmax of the undamped F estimated
// by three methods against its exact value.
//
// The reference step is x* = V diag(1 / (λ_i + d)) Vᵀ g from the symmetric eigendecomposition
// F = V Λ Vᵀ of the explicit F (Eigen's SelfAdjointEigenSolver): exact up to rounding, and
// independent of every method it judges (none of them uses an eigendecomposition).
//
// Timing (MethodMetrics::seconds) starts from (net, θ, S, g, d) and ends with x, so it includes
// what each method builds: the forward pass behind the matrix-free operator (MINRES-QLP, CG), the
// explicit Jacobian J and F = (β²/n) JᵀJ (Gauss-Jordan, Cholesky — the paper's "true inverse" was
// also computed from an explicitly built FIM), J copied into CHOLMOD's sparse form and its numeric
// factorisation (CHOLMOD; the symbolic analysis is done once, on the first update, whose time
// includes it), the layer-wise Gram J Jᵀ (Woodbury). The reference, the residuals and the
// eigenvalue estimates are computed outside the timed region.
//
// λmax estimators, all on the undamped F: power iteration and Lanczos on the matrix-free Fisher
// operator; the paper's Appendix C ascent, which needs thousands of products, on F in its
// eigenbasis diag(λ) — orthogonally similar to F, so the same estimate and the same count of
// operator applications, at O(p) per product.

#include "fisherkit/bench/fisher_system.hpp"
#include "fisherkit/bench/method.hpp"
#include "fisherkit/bench/update_report.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace fisherkit::bench {

struct StudyOptions {
  /// Tolerance and cap of the Krylov methods in the comparison: the agent's solver_rtol and
  /// solver_maxit, so that the comparison's step of the stepping method is the step the agent took.
  solvers::KrylovSettings krylov;
  /// Power iteration stops when the eigen-residual ‖F v − θ v‖ ≤ power_tolerance · θ (the
  /// Rayleigh quotient θ is then far more accurate, ~ ‖r‖² / gap), or after power_maxit products.
  double power_tolerance = 1e-4;
  int power_maxit = 1000;
  /// Lanczos (full reorthogonalisation) stops when the residual bounds of its extreme Ritz
  /// values are below lanczos_tolerance · λmax, or at a Krylov dimension of lanczos_maxit.
  double lanczos_tolerance = 1e-10;
  int lanczos_maxit = 300;
  /// The paper's Appendix C: step 0.0005, at most 10,000 steps, stop when ‖Δv‖² < 0.001 (the
  /// paper prints ">", which would stop on the first large step; see rayleigh_ascent.hpp).
  double paper_learning_rate = 5e-4;
  int paper_max_steps = 10000;
  double paper_stop = 1e-3;
  /// Start vectors of the three estimators are drawn from std::mt19937_64 seeded with
  /// (seed, update), so a replay of the run's log reproduces every estimate.
  std::uint64_t seed = 0;
  /// The methods compared, in the order of per_update.csv.
  std::vector<Method> methods = study_methods();
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const StudyOptions& options);

class InversionStudy {
 public:
  explicit InversionStudy(StudyOptions options = {});
  ~InversionStudy();
  InversionStudy(InversionStudy&&) noexcept;
  InversionStudy& operator=(InversionStudy&&) noexcept;

  /// Solves the system with every method and measures it. A method that fails numerically keeps
  /// its row (NaN step metrics); misuse (shapes, d ≤ 0) throws std::invalid_argument.
  UpdateReport compare(const FisherSystem& system);

  const StudyOptions& options() const { return options_; }

 private:
  struct State;  // per-run state reused across updates (CHOLMOD's symbolic analysis)
  StudyOptions options_;
  std::unique_ptr<State> state_;
};

}  // namespace fisherkit::bench
