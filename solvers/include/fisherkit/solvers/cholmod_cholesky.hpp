#pragma once
// Sparse Cholesky through SuiteSparse CHOLMOD, with one symbolic analysis reused across damping
// values: construct once, then solve(b, d) for as many d as needed (each new d is one numeric
// factorisation; a repeated d reuses the factor).
//
// Two forms:
//  - from_factor(J, s): A = s JᵀJ, J of m rows. CHOLMOD factorises "F Fᵀ + β I" for an
//    unsymmetric F (stype 0) without forming F Fᵀ, so F = √s Jᵀ and β = d give s JᵀJ + d I
//    straight from J (cholmod_factorize_p with beta), as Ceres does for its normal equations.
//  - from_symmetric(A): A symmetric, lower triangle read; factorises A + d I.
//
// Positive definiteness: CHOLMOD's own CHOLMOD_NOT_POSDEF (a pivot <= 0), and, as for the dense
// Cholesky, any pivot (L_jj², or D_jj of an LDLᵀ factor) at or below n · eps · max|A + d I|
// reports not_positive_definite. Non-finite entries in J or A make every solve non_finite.

#include "fisherkit/solvers/solve_result.hpp"

#include <Eigen/SparseCore>

#include <memory>
#include <string>

namespace fisherkit::solvers {

class CholmodCholesky {
 public:
  /// s JᵀJ + d I from an explicit J (dense or sparse); s <= 0 selects s = 1/m.
  static CholmodCholesky from_factor(const Matrix& j, double scale = 0);
  static CholmodCholesky from_factor(const Eigen::SparseMatrix<double>& j, double scale = 0);
  /// A + d I from a symmetric A (only the lower triangle is read).
  static CholmodCholesky from_symmetric(const Matrix& a);
  static CholmodCholesky from_symmetric(const Eigen::SparseMatrix<double>& a);

  CholmodCholesky(CholmodCholesky&&) noexcept;
  CholmodCholesky& operator=(CholmodCholesky&&) noexcept;
  ~CholmodCholesky();

  /// New values for a solver made by from_factor, keeping its symbolic analysis: J must have the
  /// shape analysed, and its nonzeros must lie in the analysed pattern (always true for a dense
  /// J, e.g. a network's Jacobian from one update to the next). A J with a nonzero outside the
  /// pattern is analysed afresh. Returns true when the analysis was reused. The next solve
  /// refactorises. Throws std::invalid_argument for a solver from from_symmetric or another shape.
  bool replace_factor(const Matrix& j, double scale = 0);

  Eigen::Index size() const;
  /// Solves (A + d I) x = b. Statuses: solved_rtol, zero_rhs, non_finite (A, J or b),
  /// not_positive_definite. Throws std::invalid_argument on a wrong size of b or a negative or
  /// non-finite d.
  SolveResult solve(ConstVectorRef b, double damping = 0);
  /// Numeric factorisations done so far (one per distinct consecutive damping value).
  int factorizations() const;
  /// Seconds spent in the one symbolic analysis.
  double analysis_seconds() const;

 private:
  struct Impl;
  explicit CholmodCholesky(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fisherkit::solvers
