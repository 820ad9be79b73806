#pragma once
// The explicit inverse by LAPACK: P (A + d I) = L U by dgetrf (partial pivoting), then
// (A + d I)⁻¹ from the factors by dgetri, and x = (A + d I)⁻¹ b. A need not be symmetric.
// 2n³ flops (2n³/3 for the factors, 4n³/3 for the inverse), nearly all in OpenBLAS's blocked
// GEMM-based code: the explicit inverse as an optimised library computes it, beside the
// hand-written Gauss-Jordan (gauss_jordan.hpp) of the same 2n³ flops.
//
// The paper's inverse came from Theano's matrix_inverse, which calls numpy.linalg.inv; numpy
// factorises with the same dgetrf but then solves L U X = P against the identity (dgesv,
// 8n³/3 flops in all) instead of calling dgetri. Both are the inverse from one partial-pivoting
// LU, equal up to rounding.
//
// Singularity: the rule of Gauss-Jordan. With partial pivoting |U(k, k)| is the largest candidate
// pivot of elimination step k — the pivot Gauss-Jordan would take — so |U(k, k)| at or below
// n · eps · max|A + d I| reports singular (detail::pivot_tolerance) and no inverse is returned;
// dgetrf's exactly zero pivot (info > 0) is one such case.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/inverse_result.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cmath>
#include <optional>
#include <vector>

namespace fisherkit::solvers {

/// (A + d I)⁻¹ by dgetrf + dgetri into `result`, whose storage is reused when the size repeats.
/// Statuses: solved_rtol, singular, non_finite. Throws std::invalid_argument for a non-square A or
/// a negative or non-finite damping.
inline void lapack_inverse(const Matrix& a, double damping, InverseResult& result) {
  detail::damped_inverse(
      "lapack_inverse", a, damping, result,
      [](Matrix& m, double tolerance) -> std::optional<detail::InversionFailure> {
        std::vector<int> pivots;
        lapack::getrf(m, pivots);
        // A finite matrix of subnormal scale can pass the relative pivot test and still overflow
        // in the reciprocals of its pivots: NaN in the factors, not a singular matrix.
        if (!m.allFinite())
          return detail::InversionFailure{Status::non_finite,
                                          "lapack_inverse: the LU factorisation overflowed"};
        for (Eigen::Index k = 0; k < m.rows(); ++k) {
          const double pivot = std::abs(m(k, k));
          if (!(pivot > tolerance))
            return detail::InversionFailure{
                Status::singular,
                detail::singular_pivot_message("lapack_inverse", pivot, k, tolerance)};
        }
        if (lapack::getri(m, pivots) != 0)
          return detail::InversionFailure{Status::non_finite,
                                          "lapack_inverse: the inverse overflowed"};
        return std::nullopt;
      });
}

inline InverseResult lapack_inverse(const Matrix& a, double damping = 0) {
  InverseResult result;
  lapack_inverse(a, damping, result);
  return result;
}

/// Solves (A + d I) x = b as x = (A + d I)⁻¹ b; when `inverse` is given it receives the inverse.
/// Statuses: solved_rtol, zero_rhs, singular, non_finite (naming A or b).
inline SolveResult lapack_inverse_solve(const Matrix& a, ConstVectorRef b, double damping = 0,
                                        Matrix* inverse = nullptr) {
  return detail::solve_with_inverse(
      "lapack_inverse", a, b, damping, inverse,
      [](const Matrix& m, double d, InverseResult& out) { lapack_inverse(m, d, out); });
}

/// The same with the inverse kept in `workspace` (its storage reused across solves).
inline SolveResult lapack_inverse_solve(const Matrix& a, ConstVectorRef b, double damping,
                                        InverseResult& workspace) {
  return detail::solve_with_inverse(
      "lapack_inverse", a, b, damping, workspace, false,
      [](const Matrix& m, double d, InverseResult& out) { lapack_inverse(m, d, out); });
}

}  // namespace fisherkit::solvers
