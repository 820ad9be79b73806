#pragma once
// Symmetric eigendecomposition A = V Λ Vᵀ (LAPACK's divide and conquer, dsyevd) as ground truth:
// λmin, λmax, the condition number of A + d I, and the minimum-length (pseudoinverse) solution
// x = Σ_{|λ_i + d| > cutoff} v_i (v_iᵀ b) / (λ_i + d) for any damping d from one decomposition.
//
// Rank cutoff: an eigenvalue μ_i = λ_i + d counts as zero when |μ_i| <= rcond · max_j |μ_j|, with
// rcond = n · eps by default (numpy.linalg.matrix_rank's rule); the golden data decided rank with
// 1e-10, far from both the rounding level and the smallest genuine eigenvalues of its cases.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace fisherkit::solvers {

struct SymmetricEigenOptions {
  /// Relative rank cutoff (see above); a value < 0 selects n · eps.
  double rcond = -1;
  /// A rank-deficient solve counts as consistent (status solved_rtol rather than
  /// least_squares_rtol) when ‖b − (A + d I) x‖ <= consistency_rtol · (‖A + d I‖₂ ‖x‖ + ‖b‖).
  double consistency_rtol = 1e-10;
};

class SymmetricEigen {
 public:
  /// Decomposes A (lower triangle read). A non-finite A gives status() == non_finite and every
  /// solve reports it (the eigenvalues and eigenvectors are then NaN, as after a breakdown).
  /// Throws std::invalid_argument for a non-square A or bad options.
  explicit SymmetricEigen(const Matrix& a, SymmetricEigenOptions options = {})
      : n_(a.rows()), options_(options) {
    detail::require_square(a, "symmetric_eigen");
    if (!(options_.consistency_rtol >= 0)) {
      throw std::invalid_argument("symmetric_eigen: consistency_rtol must be >= 0");
    }
    if (options_.rcond < 0) {
      options_.rcond = static_cast<double>(n_) * std::numeric_limits<double>::epsilon();
    }
    if (!a.allFinite()) {
      status_ = Status::non_finite;
      message_ = "symmetric_eigen: the matrix A has a non-finite entry";
    } else {
      vectors_ = a;
      if (lapack::syevd_lower(vectors_, values_) != 0) {
        status_ = Status::breakdown;
        message_ = "symmetric_eigen: the eigenvalue iteration did not converge";
      }
    }
    if (!ok()) {
      // Never half a decomposition that λmin or λmax could read as numbers.
      const double nan = std::numeric_limits<double>::quiet_NaN();
      values_ = Vector::Constant(n_, nan);
      vectors_ = Matrix::Constant(n_, n_, nan);
    }
  }

  Eigen::Index size() const { return n_; }
  Status status() const { return status_; }
  bool ok() const { return status_ == Status::solved_rtol; }
  const std::string& message() const { return message_; }

  /// Eigenvalues of A in ascending order, and the matching orthonormal eigenvectors.
  const Vector& eigenvalues() const { return values_; }
  const Matrix& eigenvectors() const { return vectors_; }
  double lambda_min() const { return n_ > 0 ? eigenvalues()[0] : 0.0; }
  double lambda_max() const { return n_ > 0 ? eigenvalues()[n_ - 1] : 0.0; }

  /// cond₂(A + d I) = max|λ_i + d| / min|λ_i + d|; infinity when an eigenvalue is under the
  /// rank cutoff (numerically singular).
  double condition_number(double damping = 0) const {
    if (n_ == 0) return 1.0;
    const Eigen::ArrayXd mu = (eigenvalues().array() + damping).abs();
    const double smallest = mu.minCoeff();
    return smallest > cutoff(mu) ? mu.maxCoeff() / smallest
                                 : std::numeric_limits<double>::infinity();
  }

  /// Number of eigenvalues of A + d I above the rank cutoff.
  Eigen::Index rank(double damping = 0) const {
    if (n_ == 0) return 0;
    const Eigen::ArrayXd mu = (eigenvalues().array() + damping).abs();
    return (mu > cutoff(mu)).count();
  }

  /// The minimum-length least-squares solution of (A + d I) x = b. Statuses: solved_rtol (full
  /// rank, or rank-deficient and consistent), least_squares_rtol (rank-deficient, inconsistent),
  /// zero_rhs, non_finite. Throws std::invalid_argument for a negative or non-finite d.
  SolveResult solve(ConstVectorRef b, double damping = 0) const {
    detail::Stopwatch clock;
    detail::require_size(b.size(), n_, "symmetric_eigen", "the right-hand side b");
    detail::require_damping(damping, "symmetric_eigen");
    SolveResult r;
    if (!ok()) {
      r = detail::failure(n_, status_, message_);
    } else if (!b.allFinite()) {
      r = detail::failure(n_, Status::non_finite,
                          "symmetric_eigen: the right-hand side b has a non-finite entry");
    } else if (b.isZero(0)) {
      r = detail::zero_solution(n_);
    } else {
      const Eigen::ArrayXd mu = eigenvalues().array() + damping;
      const double cut = cutoff(mu.abs());
      Vector coefficients = eigenvectors().transpose() * b;
      Eigen::Index kept = 0;
      for (Eigen::Index i = 0; i < n_; ++i) {
        if (std::abs(mu[i]) > cut) {
          coefficients[i] /= mu[i];
          ++kept;
        } else {
          coefficients[i] = 0;
        }
      }
      r.x.noalias() = eigenvectors() * coefficients;
      // The residual lives in the discarded eigenvectors (plus rounding): recompute it directly.
      const Vector residual =
          b - eigenvectors() * (mu * (eigenvectors().transpose() * r.x).array()).matrix();
      const double anorm = mu.abs().maxCoeff();
      r.stats.true_residual_norm = residual.norm();
      r.stats.rnorm = r.stats.true_residual_norm;
      r.stats.xnorm = r.x.norm();
      r.stats.anorm = anorm;
      r.stats.acond = condition_number(damping);
      r.stats.iterations = 1;
      const bool consistent = r.stats.true_residual_norm <=
                              options_.consistency_rtol * (anorm * r.stats.xnorm + b.norm());
      if (kept == n_ || consistent) {
        r.status = Status::solved_rtol;
        r.message = kept == n_ ? "symmetric_eigen: solved"
                               : "symmetric_eigen: minimum-length solution of a consistent "
                                 "singular system (rank " +
                                     std::to_string(kept) + " of " + std::to_string(n_) + ")";
      } else {
        r.status = Status::least_squares_rtol;
        r.message = "symmetric_eigen: minimum-length least-squares solution (rank " +
                    std::to_string(kept) + " of " + std::to_string(n_) + ", inconsistent)";
      }
    }
    r.stats.seconds = clock.seconds();
    return r;
  }

 private:
  double cutoff(const Eigen::ArrayXd& abs_mu) const { return options_.rcond * abs_mu.maxCoeff(); }

  Eigen::Index n_;
  SymmetricEigenOptions options_;
  Vector values_;
  Matrix vectors_;
  Status status_ = Status::solved_rtol;
  std::string message_ = "symmetric_eigen: decomposed";
};

/// One-shot minimum-length solve of (A + d I) x = b through the eigendecomposition.
inline SolveResult eigen_solve(const Matrix& a, ConstVectorRef b, double damping = 0,
                               SymmetricEigenOptions options = {}) {
  detail::Stopwatch clock;
  detail::require_size(b.size(), a.rows(), "symmetric_eigen", "the right-hand side b");
  SymmetricEigen eig(a, options);
  SolveResult r = eig.solve(b, damping);
  r.stats.seconds = clock.seconds();
  return r;
}

}  // namespace fisherkit::solvers
