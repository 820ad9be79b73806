#pragma once
// Gauss-Jordan inversion with partial pivoting: the paper's "true inverse" of the damped Fisher
// matrix, (A + d I)⁻¹, written out rather than delegated to Eigen's inverse(). A need not be
// symmetric.
//
// The elimination runs in place (n² storage, 2n³ flops): at step k the pivot row is scaled and a
// rank-one update clears column k from every other row, the inverse's column k taking its place;
// row interchanges are undone at the end as column interchanges. The steps are blocked so that
// nearly all of the 2n³ flops are matrix products run by BLAS dgemm. After the steps of a block
// of columns B, restricted to B, those columns hold the block's elimination matrix E (the identity
// elsewhere), and any other columns X become E Π X = Y + W Y_B − [Y_B in rows B], with Y = Π X
// (X with the block's row interchanges applied), W the block's columns and Y_B Y's rows B: one
// dgemm. Blocks are kGaussJordanPanel columns wide (16: why so narrow is said there), and each is
// itself eliminated recursively in halves (the second half updated by the first's dgemm, then the
// first by the second's) down to kGaussJordanLeaf columns of rank-one updates; row interchanges
// reach a column only when its next update does, a block of columns at a time, instead of sweeping
// the whole matrix at every step.
//
// Singularity: when the largest candidate pivot |M_ik| (i >= k) is at or below
// n · eps · max|A + d I| the matrix is reported singular (detail::pivot_tolerance) and no inverse
// is returned: a singular matrix eliminated in floating point leaves pivots of that order, and the
// "inverse" they would give is garbage.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/inverse_result.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <algorithm>
#include <optional>
#include <vector>

namespace fisherkit::solvers {

/// Columns eliminated together before the rest of the matrix is updated by one matrix product.
///
/// Narrow on purpose. A block's update multiplies by its elimination matrix E formed explicitly,
/// which holds the inverse of the block's triangular part: the wider the block, the larger E and
/// the rounding it spreads. Gauss-Jordan's left residual ‖X A − I‖ does not notice, but the
/// solve's ‖A X b − b‖ does: on golden c02 (p = 450, F = JᵀJ/64 + 1e-4 I, the low rank plus small
/// damping of every Fisher system here) the unblocked elimination leaves ‖A x − b‖ / ‖b‖ =
/// 9.9e-11, panels of 8 and 16 columns 2.0e-10 and 2.4e-10, 32 and 64 4.9e-10 and 1.2e-9, 128
/// 1.9e-7 (and 24 or 48 up to 3e-8: the error follows where the block boundaries fall). At p =
/// 450 the 16-wide panels are as fast as the 128-wide, at p = 1,500 about 25 % slower.
inline constexpr Eigen::Index kGaussJordanPanel = 16;
/// Within a panel, blocks this narrow are eliminated by rank-one updates.
inline constexpr Eigen::Index kGaussJordanLeaf = 8;

namespace detail {

/// The in-place elimination of gauss_jordan_inverse on m = A + d I, blocked as described above
/// (panel and leaf widths as parameters, for the tests and benchmarks of other widths). On success
/// m holds (A + d I)⁻¹; otherwise `failed_column` names the first column whose largest candidate
/// pivot, `failed_pivot`, was at or below `tolerance`, and m is garbage.
class GaussJordanElimination {
 public:
  GaussJordanElimination(Matrix& m, double tolerance, Eigen::Index panel = kGaussJordanPanel,
                         Eigen::Index leaf = kGaussJordanLeaf)
      : m_(m),
        n_(m.rows()),
        tol_(tolerance),
        panel_(std::max<Eigen::Index>(panel, 1)),
        leaf_(std::max<Eigen::Index>(leaf, 1)),
        swaps_(static_cast<std::size_t>(n_)),
        column_(n_) {}

  bool run() {
    for (Eigen::Index c0 = 0; c0 < n_; c0 += panel_) {
      const Eigen::Index w = std::min(panel_, n_ - c0);
      if (!eliminate(c0, w)) return false;
      update(c0, w, 0, c0);
      update(c0, w, c0 + w, n_ - c0 - w);
    }
    for (Eigen::Index k = n_ - 1; k >= 0; --k) {
      const Eigen::Index p = swaps_[static_cast<std::size_t>(k)];
      if (p != k) m_.col(p).swap(m_.col(k));
    }
    return true;
  }

  Eigen::Index failed_column = -1;
  double failed_pivot = 0;

 private:
  // The steps of columns [c0, c0 + w), restricted to those columns.
  bool eliminate(Eigen::Index c0, Eigen::Index w) {
    if (w <= leaf_) return eliminate_leaf(c0, w);
    const Eigen::Index h = w / 2;
    if (!eliminate(c0, h)) return false;
    update(c0, h, c0 + h, w - h);
    if (!eliminate(c0 + h, w - h)) return false;
    update(c0 + h, w - h, c0, h);
    return true;
  }

  bool eliminate_leaf(Eigen::Index c0, Eigen::Index w) {
    auto leaf = m_.middleCols(c0, w);
    for (Eigen::Index k = c0; k < c0 + w; ++k) {
      Eigen::Index offset = 0;
      const double largest = m_.col(k).tail(n_ - k).cwiseAbs().maxCoeff(&offset);
      if (!(largest > tol_)) {
        failed_column = k;
        failed_pivot = largest;
        return false;
      }
      const Eigen::Index p = k + offset;
      swaps_[static_cast<std::size_t>(k)] = p;
      if (p != k) leaf.row(p).swap(leaf.row(k));
      const double pivot_inverse = 1.0 / m_(k, k);
      m_(k, k) = 1.0;
      leaf.row(k) *= pivot_inverse;  // (k, k) now holds 1/pivot, the inverse's entry
      column_ = m_.col(k);
      column_[k] = 0.0;
      m_.col(k).setZero();
      m_(k, k) = pivot_inverse;
      pivot_row_ = leaf.row(k);
      leaf.noalias() -= column_ * pivot_row_;
    }
    return true;
  }

  // Columns [x0, x0 + xw) ← E Π of the block [b0, b0 + bw) (see the file comment).
  void update(Eigen::Index b0, Eigen::Index bw, Eigen::Index x0, Eigen::Index xw) {
    if (xw == 0) return;
    auto x = m_.middleCols(x0, xw);
    // The block's interchanges, column by column: each column's swaps stay in its cache lines.
    for (Eigen::Index j = 0; j < xw; ++j) {
      double* col = x.col(j).data();
      for (Eigen::Index k = b0; k < b0 + bw; ++k) {
        const Eigen::Index p = swaps_[static_cast<std::size_t>(k)];
        if (p != k) std::swap(col[k], col[p]);
      }
    }
    pivot_rows_ = x.middleRows(b0, bw);
    blas::gemm(blas::Op::none, blas::Op::none, 1.0, m_.middleCols(b0, bw), pivot_rows_, 1.0, x);
    x.middleRows(b0, bw) -= pivot_rows_;
  }

  Matrix& m_;
  Eigen::Index n_;
  double tol_;
  Eigen::Index panel_, leaf_;
  std::vector<Eigen::Index> swaps_;
  Vector column_;
  Eigen::RowVectorXd pivot_row_;
  Matrix pivot_rows_;
};

}  // namespace detail

/// (A + d I)⁻¹ by Gauss-Jordan elimination into `result`, whose storage is reused when the size
/// repeats (fresh p × p memory costs this project's machine about 3 ms per MB to fault in).
/// Statuses: solved_rtol, singular, non_finite. Throws std::invalid_argument for a non-square A or
/// a negative or non-finite damping.
inline void gauss_jordan_inverse(const Matrix& a, double damping, InverseResult& result) {
  detail::damped_inverse(
      "gauss_jordan", a, damping, result,
      [](Matrix& m, double tolerance) -> std::optional<detail::InversionFailure> {
        detail::GaussJordanElimination elimination(m, tolerance);
        if (elimination.run()) return std::nullopt;
        return detail::InversionFailure{
            Status::singular,
            detail::singular_pivot_message("gauss_jordan", elimination.failed_pivot,
                                           elimination.failed_column, tolerance)};
      });
}

inline InverseResult gauss_jordan_inverse(const Matrix& a, double damping = 0) {
  InverseResult result;
  gauss_jordan_inverse(a, damping, result);
  return result;
}

/// Solves (A + d I) x = b as x = (A + d I)⁻¹ b; when `inverse` is given it receives the inverse.
/// Statuses: solved_rtol, zero_rhs, singular, non_finite (naming A or b).
inline SolveResult gauss_jordan_solve(const Matrix& a, ConstVectorRef b, double damping = 0,
                                      Matrix* inverse = nullptr) {
  return detail::solve_with_inverse(
      "gauss_jordan", a, b, damping, inverse,
      [](const Matrix& m, double d, InverseResult& out) { gauss_jordan_inverse(m, d, out); });
}

/// The same with the inverse kept in `workspace` (its storage reused across solves).
inline SolveResult gauss_jordan_solve(const Matrix& a, ConstVectorRef b, double damping,
                                      InverseResult& workspace) {
  return detail::solve_with_inverse(
      "gauss_jordan", a, b, damping, workspace, false,
      [](const Matrix& m, double d, InverseResult& out) { gauss_jordan_inverse(m, d, out); });
}

}  // namespace fisherkit::solvers
