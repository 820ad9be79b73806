#pragma once
// Exact low-rank solve of (s JᵀJ + d I) x = b, J of m rows and p columns, d > 0, by the
// Woodbury identity:  x = (b − s Jᵀ (s J Jᵀ + d I)⁻¹ J b) / d.
// When b = Jᵀ c is given through c (a gradient and its cotangent, the usual case of a Fisher
// system), the push-through identity (s JᵀJ + d I) Jᵀ = Jᵀ (s J Jᵀ + d I) gives instead
// x = Jᵀ (s J Jᵀ + d I)⁻¹ c: no J b, and no difference of two nearly equal vectors to lose digits
// in when d ≪ s‖G‖ (solve_cotangent).
// With the Fisher average s = 1/m this is x = (b − Jᵀ (J Jᵀ + m d I)⁻¹ J b) / d. The only
// factorisation is an m × m Cholesky of s G + d I (G = J Jᵀ, the Gram matrix), so a solve costs
// one J v, one Jᵀ u and O(m³/3) instead of the O(p³/3) of a dense Cholesky of the p × p matrix.
//
// The factor is any LowRankFactor: an explicit J (DenseFactor) or an object that supplies the
// products and the Gram matrix without forming J (the fisher library's). WoodburySolver computes
// G once and keeps it (and the Cholesky of the last damping value) across solves; woodbury_solve is
// the one-shot form.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/low_rank_factor.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers {

struct WoodburyOptions {
  /// s in s JᵀJ + d I; a value <= 0 selects the Fisher average s = 1/m.
  double scale = 0;
  /// Steps of iterative refinement x += A⁻¹ (b − A x), each one more J v and Jᵀ u (and one for
  /// the residual). The plain formula loses accuracy to cancellation when d ≪ s‖G‖; one step
  /// brings it back to the level of a dense Cholesky.
  int refinement_steps = 0;
  /// Recompute ‖b − A x‖ at exit through the products (one more J v and Jᵀ u).
  bool compute_residual = false;
};

/// The m × m and p-sized storage of a WoodburySolver. A solver given one reuses it, so a loop of
/// solves at one size (a training run) allocates nothing after the first: fresh pages of the
/// Gram's size (2 MB at m = 512) cost more to fault in than the factorisation takes.
struct WoodburyWorkspace {
  Matrix gram;
  Matrix k;
  Vector u, residual, correction;
};

template <LowRankFactor Factor>
class WoodburySolver {
 public:
  /// Computes the Gram matrix G = J Jᵀ once; the factor must outlive the solver.
  explicit WoodburySolver(const Factor& factor, WoodburyOptions options = {})
      : WoodburySolver(factor, options, own_) {}
  /// The same with its storage in `workspace`, which must outlive the solver and serve one
  /// solver at a time.
  WoodburySolver(const Factor& factor, WoodburyOptions options, WoodburyWorkspace& workspace)
      : factor_(&factor),
        options_(options),
        ws_(&workspace),
        gram_(workspace.gram),
        k_(workspace.k),
        u_(workspace.u) {
    if (factor.rows() < 1 || factor.cols() < 1) {
      throw std::invalid_argument("woodbury: the factor J must have at least one row and column");
    }
    if (options_.refinement_steps < 0) {
      throw std::invalid_argument("woodbury: refinement_steps must be >= 0");
    }
    if (!(options_.scale > 0)) options_.scale = 1.0 / static_cast<double>(factor.rows());
    if (!std::isfinite(options_.scale))
      throw std::invalid_argument("woodbury: scale must be finite");
    factor.gram(gram_);
    detail::require_size(gram_.rows(), factor.rows(), "woodbury", "Gram matrix rows");
    detail::require_size(gram_.cols(), factor.rows(), "woodbury", "Gram matrix columns");
    gram_finite_ = gram_.allFinite();
  }

  WoodburySolver(const WoodburySolver&) = delete;  // it may hold references into itself
  WoodburySolver& operator=(const WoodburySolver&) = delete;

  Eigen::Index rows() const { return factor_->rows(); }  ///< m
  Eigen::Index size() const { return factor_->cols(); }  ///< p, the size of the system
  double scale() const { return options_.scale; }
  const Matrix& gram() const { return gram_; }

  /// Solves (s JᵀJ + d I) x = b for d > 0 (std::invalid_argument otherwise). Statuses:
  /// solved_rtol, zero_rhs, non_finite (b, G or a product), not_positive_definite (the m × m
  /// pivot fell below m · eps · ‖s G + d I‖_max, i.e. d is negligible against s G).
  SolveResult solve(ConstVectorRef b, double damping) {
    SolveResult r;
    solve(b, damping, r);
    return r;
  }

  /// Solves (s JᵀJ + d I) x = Jᵀ c for d > 0, given c (size m), as x = Jᵀ (s J Jᵀ + d I)⁻¹ c: one
  /// product Jᵀ u. Refinement steps refine u in the m-dimensional space against the kept Gram
  /// (no products); compute_residual forms b = Jᵀ c for it. Statuses as solve().
  void solve_cotangent(ConstVectorRef c, double damping, SolveResult& r) {
    detail::Stopwatch clock;
    detail::require_size(c.size(), rows(), "woodbury", "the cotangent c (b = Jᵀ c)");
    check_damping(damping);
    if (auto failed = solve_cotangent_impl(c, damping, r)) r = std::move(*failed);
    r.stats.seconds = clock.seconds();
  }

  /// The same into `r`, whose x keeps its storage when the size repeats.
  void solve(ConstVectorRef b, double damping, SolveResult& r) {
    detail::Stopwatch clock;
    detail::require_size(b.size(), size(), "woodbury", "the right-hand side b");
    check_damping(damping);
    if (auto failed = solve_impl(b, damping, r)) r = std::move(*failed);
    r.stats.seconds = clock.seconds();
  }

 private:
  static void check_damping(double damping) {
    if (!std::isfinite(damping) || !(damping > 0)) {
      throw std::invalid_argument("woodbury: damping must be finite and > 0, got " +
                                  std::to_string(damping));
    }
  }

  // What both forms check before solving: a finite input (named `what`) and Gram, a zero input
  // (the zero solution), and the factor of s G + d I. An early result, or nullopt to go on.
  std::optional<SolveResult> checked_and_factored(ConstVectorRef input, const char* what,
                                                  double damping) {
    const Eigen::Index p = size();
    if (!input.allFinite()) {
      return detail::failure(p, Status::non_finite,
                             std::string("woodbury: ") + what + " has a non-finite entry");
    }
    if (!gram_finite_) {
      return detail::failure(p, Status::non_finite,
                             "woodbury: the Gram matrix J Jᵀ has a non-finite entry");
    }
    if (input.isZero(0)) return detail::zero_solution(p);
    return factorize(damping);
  }

  std::optional<SolveResult> solve_cotangent_impl(ConstVectorRef c, double damping,
                                                  SolveResult& r) {
    const Eigen::Index p = size();
    if (auto stop = checked_and_factored(c, "the cotangent c (b = Jᵀ c)", damping)) return stop;

    r.stats = SolveStats{};
    u_ = c;
    lapack::potrs_lower(k_, u_);
    Vector& rho = ws_->correction;  // m-sized here: c − K u
    for (int step = 0; step < options_.refinement_steps; ++step) {
      rho.noalias() = c - damping * u_;
      rho.noalias() -= options_.scale * (gram_.template selfadjointView<Eigen::Lower>() * u_);
      lapack::potrs_lower(k_, rho);
      u_ += rho;
    }
    r.x.resize(p);
    factor_->multiply_transpose(u_, r.x);
    if (!r.x.allFinite()) {
      return detail::failure(p, Status::non_finite,
                             "woodbury: a product Jᵀ u or the solution is non-finite");
    }
    if (options_.compute_residual) {
      Vector& b = ws_->residual;
      b.resize(p);
      factor_->multiply_transpose(c, b);
      Vector residual(p);
      residual_of(b, damping, r.x, residual);
      r.stats.true_residual_norm = residual.norm();
      r.stats.rnorm = r.stats.true_residual_norm;
    }
    r.status = Status::solved_rtol;
    r.message = "woodbury: solved through the m x m Cholesky of s J Jᵀ + d I, from b = Jᵀ c";
    r.stats.iterations = 1 + options_.refinement_steps;
    r.stats.xnorm = r.x.norm();
    return std::nullopt;
  }

  // The solution into r; a failure is returned instead.
  std::optional<SolveResult> solve_impl(ConstVectorRef b, double damping, SolveResult& r) {
    const Eigen::Index p = size();
    if (auto stop = checked_and_factored(b, "the right-hand side b", damping)) return stop;

    r.stats = SolveStats{};
    r.x.resize(p);
    if (!apply_inverse(b, damping, r.x)) {
      return detail::failure(p, Status::non_finite,
                             "woodbury: a product J v or Jᵀ u is non-finite");
    }
    Vector& residual = ws_->residual;
    Vector& correction = ws_->correction;
    residual.resize(p);
    correction.resize(p);
    for (int step = 0; step < options_.refinement_steps; ++step) {
      residual_of(b, damping, r.x, residual);
      if (!apply_inverse(residual, damping, correction)) {
        return detail::failure(p, Status::non_finite,
                               "woodbury: a product J v or Jᵀ u is non-finite");
      }
      r.x += correction;
    }
    if (options_.compute_residual) {
      residual_of(b, damping, r.x, residual);
      r.stats.true_residual_norm = residual.norm();
      r.stats.rnorm = r.stats.true_residual_norm;
    }
    if (!r.x.allFinite()) {
      return detail::failure(p, Status::non_finite, "woodbury: the solution is non-finite");
    }
    r.status = Status::solved_rtol;
    r.message = "woodbury: solved through the m x m Cholesky of s J Jᵀ + d I";
    r.stats.iterations = 1 + options_.refinement_steps;
    r.stats.xnorm = r.x.norm();
    return std::nullopt;
  }

  // Factorises K = s G + d I (dpotrf) unless the last call already did for this damping value.
  std::optional<SolveResult> factorize(double damping) {
    if (factored_damping_ == damping) return std::nullopt;
    factored_damping_.reset();
    // The lower triangle only: dpotrf and dpotrs read no other (half an m × m pass saved).
    k_.resize(gram_.rows(), gram_.cols());
    k_.triangularView<Eigen::Lower>() = options_.scale * gram_;
    k_.diagonal().array() += damping;
    const Eigen::Index m = k_.rows();
    const detail::CholeskyPivots pivots = detail::cholesky_in_place(k_);
    if (pivots.info > 0) {
      return detail::failure(size(), Status::not_positive_definite,
                             "woodbury: s J Jᵀ + d I is not positive definite");
    }
    if (!pivots.ok()) {
      return detail::failure(
          size(), Status::not_positive_definite,
          "woodbury: a pivot of s J Jᵀ + d I (" + detail::format(pivots.min_pivot) +
              ") is negligible against m * eps * max|K| = " + detail::format(pivots.tolerance) +
              " (m = " + std::to_string(m) + ")");
    }
    factored_damping_ = damping;
    return std::nullopt;
  }

  // out = (b − s Jᵀ K⁻¹ J b) / d; false when a product is non-finite.
  bool apply_inverse(ConstVectorRef b, double damping, Vector& out) {
    u_.resize(rows());
    factor_->multiply(b, u_);
    if (!u_.allFinite()) return false;
    lapack::potrs_lower(k_, u_);
    factor_->multiply_transpose(u_, out);
    if (!out.allFinite()) return false;
    out = (b - options_.scale * out) / damping;  // elementwise: no temporary
    return true;
  }

  // residual = b − (s JᵀJ x + d x)
  void residual_of(ConstVectorRef b, double damping, const Vector& x, Vector& residual) {
    u_.resize(rows());
    factor_->multiply(x, u_);
    factor_->multiply_transpose(u_, residual);
    residual = b - options_.scale * residual - damping * x;
  }

  WoodburyWorkspace own_;  // first: the references below may point into it
  const Factor* factor_;
  WoodburyOptions options_;
  WoodburyWorkspace* ws_;
  Matrix& gram_;
  bool gram_finite_ = true;
  Matrix& k_;  // the Cholesky factor of s G + d I in its lower triangle
  std::optional<double> factored_damping_;
  Vector& u_;
};

/// One-shot form: forms the Gram matrix, factorises and solves once.
template <LowRankFactor Factor>
SolveResult woodbury_solve(const Factor& factor, ConstVectorRef b, double damping,
                           WoodburyOptions options = {}) {
  detail::Stopwatch clock;
  WoodburySolver<Factor> solver(factor, options);
  SolveResult r = solver.solve(b, damping);
  r.stats.seconds = clock.seconds();
  return r;
}

}  // namespace fisherkit::solvers
