#pragma once
// Gauss-Jordan inversion with partial pivoting: the paper's "true inverse" of the damped Fisher
// matrix, (A + d I)⁻¹, written out rather than delegated to Eigen's inverse(). A need not be
// symmetric.
//
// The elimination runs in place (n² storage, 2n³ flops): at step k the pivot row is scaled and a
// rank-one update clears column k from every other row, the inverse's column k taking its place;
// row interchanges are undone at the end as column interchanges. Steps are grouped in panels of
// kGaussJordanPanel columns: within a panel the rank-one updates touch the panel only, and the
// rest of the matrix is then updated by one matrix product (the same arithmetic, reordered so it
// runs from cache instead of streaming the whole matrix through memory at every step).
//
// Singularity: when the largest candidate pivot |M_ik| (i >= k) is at or below
// n · eps · max|A + d I| the matrix is reported singular (detail::pivot_tolerance) and no inverse
// is returned: a singular matrix eliminated in floating point leaves pivots of that order, and the
// "inverse" they would give is garbage.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace fisherkit::solvers {

/// Columns eliminated together before the rest of the matrix is updated by one matrix product.
inline constexpr Eigen::Index kGaussJordanPanel = 64;

struct InverseResult {
  Matrix inverse;  ///< (A + d I)⁻¹ when ok(); NaN otherwise
  Status status = Status::solved_rtol;
  std::string message;
  double seconds = 0;
  bool ok() const { return status == Status::solved_rtol; }
};

/// (A + d I)⁻¹ by Gauss-Jordan elimination. Statuses: solved_rtol, singular, non_finite.
/// Throws std::invalid_argument for a non-square A or a negative or non-finite damping.
inline InverseResult gauss_jordan_inverse(const Matrix& a, double damping = 0) {
  detail::Stopwatch clock;
  detail::require_square(a, "gauss_jordan");
  detail::require_damping(damping, "gauss_jordan");
  const Eigen::Index n = a.rows();
  InverseResult result;
  auto fail = [&](Status status, std::string message) {
    result.inverse = Matrix::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    result.status = status;
    result.message = std::move(message);
    result.seconds = clock.seconds();
    return result;
  };
  if (!a.allFinite())
    return fail(Status::non_finite, "gauss_jordan: the matrix A has a non-finite entry");

  Matrix& m = result.inverse;
  m = a;
  m.diagonal().array() += damping;
  const double tol = detail::pivot_tolerance(n, n > 0 ? m.cwiseAbs().maxCoeff() : 0.0);
  std::vector<Eigen::Index> swaps(static_cast<std::size_t>(n));
  Vector column(n);
  Eigen::RowVectorXd pivot_row;
  Matrix pivot_rows;
  for (Eigen::Index c0 = 0; c0 < n; c0 += kGaussJordanPanel) {
    const Eigen::Index nb = std::min(kGaussJordanPanel, n - c0);
    auto panel = m.middleCols(c0, nb);
    // Gauss-Jordan on the panel's columns only; rows are swapped across the whole matrix.
    for (Eigen::Index k = c0; k < c0 + nb; ++k) {
      Eigen::Index offset = 0;
      const double largest = m.col(k).tail(n - k).cwiseAbs().maxCoeff(&offset);
      const Eigen::Index p = k + offset;
      if (!(largest > tol)) {
        return fail(Status::singular,
                    "gauss_jordan: A + d I is singular (pivot " + detail::format(largest) +
                        " in column " + std::to_string(k) +
                        " is <= n * eps * max|A + d I| = " + detail::format(tol) + ")");
      }
      swaps[static_cast<std::size_t>(k)] = p;
      if (p != k) m.row(p).swap(m.row(k));
      const double pivot_inverse = 1.0 / m(k, k);
      m(k, k) = 1.0;
      panel.row(k) *= pivot_inverse;  // (k, k) now holds 1/pivot, the inverse's entry
      column = m.col(k);
      column[k] = 0.0;
      m.col(k).setZero();
      m(k, k) = pivot_inverse;
      pivot_row = panel.row(k);
      panel.noalias() -= column * pivot_row;
    }
    // The panel now holds the columns of its elimination matrix E (the identity elsewhere), so
    // the other columns X become E X = X + W X_P − [X_P in rows P]: one matrix product.
    auto update = [&](auto x) {
      if (x.cols() == 0) return;
      pivot_rows = x.middleRows(c0, nb);
      x.noalias() += panel * pivot_rows;
      x.middleRows(c0, nb) -= pivot_rows;
    };
    update(m.leftCols(c0));
    update(m.rightCols(n - c0 - nb));
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const Eigen::Index p = swaps[static_cast<std::size_t>(k)];
    if (p != k) m.col(p).swap(m.col(k));
  }
  if (!m.allFinite()) return fail(Status::non_finite, "gauss_jordan: the inverse overflowed");
  result.message = "gauss_jordan: inverted";
  result.seconds = clock.seconds();
  return result;
}

/// Solves (A + d I) x = b as x = (A + d I)⁻¹ b; when `inverse` is given it receives the inverse.
/// Statuses: solved_rtol, zero_rhs, singular, non_finite (naming A or b).
inline SolveResult gauss_jordan_solve(const Matrix& a, ConstVectorRef b, double damping = 0,
                                      Matrix* inverse = nullptr) {
  detail::Stopwatch clock;
  detail::require_square(a, "gauss_jordan");
  detail::require_size(b.size(), a.rows(), "gauss_jordan", "the right-hand side b");
  detail::require_damping(damping, "gauss_jordan");
  SolveResult r;
  if (!a.allFinite()) {
    r = detail::failure(a.rows(), Status::non_finite,
                        "gauss_jordan: the matrix A has a non-finite entry");
  } else if (!b.allFinite()) {
    r = detail::failure(a.rows(), Status::non_finite,
                        "gauss_jordan: the right-hand side b has a non-finite entry");
  } else if (b.isZero(0) && inverse == nullptr) {
    r = detail::zero_solution(a.rows());
  } else {
    InverseResult inv = gauss_jordan_inverse(a, damping);
    if (!inv.ok()) {
      r = detail::failure(a.rows(), inv.status, inv.message);
    } else if (b.isZero(0)) {
      r = detail::zero_solution(a.rows());
    } else {
      r.x.noalias() = inv.inverse * b;
      r.status = Status::solved_rtol;
      r.message = "gauss_jordan: solved with the explicit inverse";
      r.stats.iterations = 1;
      r.stats.xnorm = r.x.norm();
    }
    if (inverse != nullptr) *inverse = std::move(inv.inverse);
  }
  r.stats.seconds = clock.seconds();
  return r;
}

}  // namespace fisherkit::solvers
