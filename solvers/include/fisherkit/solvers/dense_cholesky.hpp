#pragma once
// Dense Cholesky (Eigen's LLT) of A + d I for a symmetric A: the exact reference solve for SPD
// systems. Only the lower triangle of A is read.
//
// Positive definiteness is decided by the pivots, not by Eigen's info() alone: LLT fails only on
// a pivot <= 0, and a singular PSD matrix usually leaves rounding-level positive pivots that would
// give a garbage solution. A pivot (L_jj²) at or below n · eps · max|A + d I| reports
// not_positive_definite (see detail::pivot_tolerance); an SPD matrix with cond ≪ 1/(n eps) passes.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <Eigen/Cholesky>

#include <optional>
#include <string>

namespace fisherkit::solvers {

/// Factorises A + d I once; solve() then costs two triangular solves per right-hand side.
class DenseCholesky {
 public:
  /// Factorises; check status() (solved_rtol when the factor is usable, non_finite or
  /// not_positive_definite otherwise). Throws std::invalid_argument on a non-square A or a
  /// negative or non-finite damping.
  DenseCholesky(const Matrix& a, double damping = 0) : n_(a.rows()) {
    detail::Stopwatch clock;
    detail::require_square(a, "dense_cholesky");
    detail::require_damping(damping, "dense_cholesky");
    if (!a.allFinite()) {
      status_ = Status::non_finite;
      message_ = "dense_cholesky: the matrix A has a non-finite entry";
    } else {
      Matrix shifted = a.selfadjointView<Eigen::Lower>();
      shifted.diagonal().array() += damping;
      const double scale = n_ > 0 ? shifted.cwiseAbs().maxCoeff() : 0.0;
      const double tol = detail::pivot_tolerance(n_, scale);
      llt_.compute(shifted);
      const double min_pivot =
          n_ > 0 ? llt_.matrixLLT().diagonal().array().square().minCoeff() : 1.0;
      if (llt_.info() != Eigen::Success || !(min_pivot > tol)) {
        status_ = Status::not_positive_definite;
        message_ =
            "dense_cholesky: A + d I is not positive definite (a pivot is <= n * eps * "
            "max|A + d I| = " +
            detail::format(tol) + ")";
      }
    }
    factor_seconds_ = clock.seconds();
  }

  Eigen::Index size() const { return n_; }
  Status status() const { return status_; }
  bool ok() const { return status_ == Status::solved_rtol; }
  const std::string& message() const { return message_; }
  /// The lower Cholesky factor L of A + d I (meaningful when ok()).
  Matrix matrix_l() const { return llt_.matrixL(); }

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
      r.x = llt_.solve(b);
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
  Eigen::Index n_;
  Eigen::LLT<Matrix> llt_;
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
