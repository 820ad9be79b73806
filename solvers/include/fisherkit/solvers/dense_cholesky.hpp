#pragma once
// Dense Cholesky (LAPACK dpotrf / dpotrs) of A + d I for a symmetric A: the exact reference solve
// for SPD systems. Only the lower triangle of A is read.
//
// Positive definiteness is decided by the pivots, not by dpotrf's info alone: dpotrf fails only on
// a pivot <= 0, and a singular PSD matrix usually leaves rounding-level positive pivots that would
// give a garbage solution. A pivot (L_jj²) at or below n · eps · max|A + d I| reports
// not_positive_definite (see detail::pivot_tolerance); an SPD matrix with cond ≪ 1/(n eps) passes.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <algorithm>
#include <optional>
#include <string>

namespace fisherkit::solvers {

namespace detail {

/// What a Cholesky factorisation in place found: ok() when dpotrf finished and every pivot L_jj²
/// is above tolerance = pivot_tolerance(n, max|K|), K the matrix factorised.
struct CholeskyPivots {
  int info = 0;          ///< dpotrf's: k > 0 when the leading minor of order k is not PD
  double min_pivot = 0;  ///< min_j L_jj² (meaningful when info == 0)
  double tolerance = 0;
  bool ok() const { return info == 0 && min_pivot > tolerance; }
};

/// Factorises the lower triangle of the square k in place, K = L Lᵀ (L in k's lower triangle,
/// the strict upper triangle left as it was), and reports the pivots.
inline CholeskyPivots cholesky_in_place(Matrix& k) {
  const Eigen::Index n = k.rows();
  double scale = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    scale = std::max(scale, k.col(j).tail(n - j).cwiseAbs().maxCoeff());
  CholeskyPivots c;
  c.tolerance = pivot_tolerance(n, scale);
  c.info = lapack::potrf_lower(k);
  c.min_pivot = n > 0 && c.info == 0 ? k.diagonal().array().square().minCoeff() : 1.0;
  return c;
}

}  // namespace detail

/// Factorises A + d I once; solve() then costs two triangular solves per right-hand side.
class DenseCholesky {
 public:
  /// The factorisation of the 0 × 0 matrix, for factorize() to fill.
  DenseCholesky() = default;

  /// Factorises; check status() (solved_rtol when the factor is usable, non_finite or
  /// not_positive_definite otherwise). Throws std::invalid_argument on a non-square A or a
  /// negative or non-finite damping.
  DenseCholesky(const Matrix& a, double damping = 0) { factorize(a, damping); }

  /// Factorises A + d I as the constructor does, into the storage of the previous factorisation
  /// when the size repeats. A p × p factor is p² · 8 bytes of fresh memory otherwise, and the
  /// kernel's first touch of it costs this project's virtual machine about 3 ms per MB (0.6 s at
  /// p = 4803, most of a dpotrf's time): a method kept across solves pays it once.
  void factorize(const Matrix& a, double damping = 0) {
    detail::Stopwatch clock;
    detail::require_square(a, "dense_cholesky");
    detail::require_damping(damping, "dense_cholesky");
    n_ = a.rows();
    status_ = Status::solved_rtol;
    message_ = "dense_cholesky: factorised";
    if (!a.allFinite()) {
      status_ = Status::non_finite;
      message_ = "dense_cholesky: the matrix A has a non-finite entry";
    } else {
      factor_ = a;
      factor_.diagonal().array() += damping;
      const detail::CholeskyPivots pivots = detail::cholesky_in_place(factor_);
      if (pivots.info > 0) {
        status_ = Status::not_positive_definite;
        message_ = "dense_cholesky: A + d I is not positive definite (its leading minor of order " +
                   std::to_string(pivots.info) + " is not)";
      } else if (!pivots.ok()) {
        status_ = Status::not_positive_definite;
        message_ =
            "dense_cholesky: A + d I is not positive definite (a pivot is <= n * eps * "
            "max|A + d I| = " +
            detail::format(pivots.tolerance) + ")";
      }
    }
    factor_seconds_ = clock.seconds();
  }

  Eigen::Index size() const { return n_; }
  Status status() const { return status_; }
  bool ok() const { return status_ == Status::solved_rtol; }
  const std::string& message() const { return message_; }
  /// The lower Cholesky factor L of A + d I (meaningful when ok()).
  Matrix matrix_l() const { return factor_.triangularView<Eigen::Lower>(); }

  SolveResult solve(ConstVectorRef b) const {
    detail::Stopwatch clock;
    detail::require_size(b.size(), n_, "dense_cholesky", "the right-hand side b");
    SolveResult r;
    if (!ok()) {
      r = detail::failure(n_, status_, message_);
    } else if (!b.allFinite()) {
      r = detail::failure(n_, Status::non_finite,
                          "dense_cholesky: the right-hand side b has a non-finite entry");
    } else if (b.isZero(0)) {
      r = detail::zero_solution(n_);
    } else {
      r.x = b;
      lapack::potrs_lower(factor_, r.x);
      r.status = Status::solved_rtol;
      r.message = "dense_cholesky: solved";
      r.stats.iterations = 1;
      r.stats.xnorm = r.x.norm();
    }
    r.stats.seconds = clock.seconds();
    return r;
  }

  double factor_seconds() const { return factor_seconds_; }

 private:
  Eigen::Index n_ = 0;
  Matrix factor_;  // L in the lower triangle; the upper triangle holds A's
  Status status_ = Status::solved_rtol;
  std::string message_ = "dense_cholesky: factorised";
  double factor_seconds_ = 0;
};

/// Solves (A + d I) x = b by a dense Cholesky (A symmetric, lower triangle read).
inline SolveResult dense_cholesky(const Matrix& a, ConstVectorRef b, double damping = 0) {
  detail::Stopwatch clock;
  detail::require_size(b.size(), a.rows(), "dense_cholesky", "the right-hand side b");
  DenseCholesky chol(a, damping);
  SolveResult r = chol.solve(b);
  r.stats.seconds = clock.seconds();
  return r;
}

}  // namespace fisherkit::solvers
