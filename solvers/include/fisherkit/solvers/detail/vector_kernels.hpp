#pragma once
// Fused element-wise loops for the Krylov solvers: one pass over memory where Eigen expressions
// would make several, with four partial sums so reductions pipeline (and vectorise) without
// -ffast-math. Each kernel calls f(i) for every index and sums what it returns.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fisherkit::solvers::detail {

template <class F>
inline double fused_sum(Eigen::Index n, F&& f) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  Eigen::Index i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += f(i);
    s1 += f(i + 1);
    s2 += f(i + 2);
    s3 += f(i + 3);
  }
  for (; i < n; ++i) s0 += f(i);
  return (s0 + s1) + (s2 + s3);
}

template <class F>
inline void fused_for(Eigen::Index n, F&& f) {
  for (Eigen::Index i = 0; i < n; ++i) f(i);
}

/// Whether a sum of squares (or a dot product rᵀM⁻¹r) is exact to rounding: finite, and large
/// enough that entries whose squares underflowed contribute below eps² relative to it.
inline bool exact_sum_of_squares(double sum) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  return sum >= std::numeric_limits<double>::min() / (eps * eps) &&
         sum <= std::numeric_limits<double>::max();
}

/// ‖v‖ from `sum_of_squares`, Σ v_i² as a kernel summed it: its square root where that is exact,
/// Eigen's scaled stableNorm where it overflowed (an entry beyond about 1e154) or may have lost
/// entries to underflow (below about 1e-154), so that a solve of (c A) x = c b behaves as one of
/// A x = b for any representable c. Not finite when v is not.
template <class V>
inline double norm_from_sum_of_squares(double sum_of_squares, const V& v) {
  if (exact_sum_of_squares(sum_of_squares)) return std::sqrt(sum_of_squares);
  return v.stableNorm();
}

/// ‖v‖: Eigen's norm() where its sum of squares is exact (the very call, so that the numbers are
/// those of v.norm() bit for bit), its scaled stableNorm where that sum over- or underflowed.
template <class V>
inline double norm_of(const V& v) {
  const double n = v.norm();
  if (exact_sum_of_squares(n * n)) return n;
  return v.stableNorm();
}

/// √(rᵀz) for finite r and z whose unscaled dot product over- or underflows: both are scaled to
/// unit max-norm first. NaN when rᵀz < 0.
template <class V>
inline double sqrt_dot_scaled(const V& r, const V& z) {
  const double a = r.template lpNorm<Eigen::Infinity>();
  const double c = z.template lpNorm<Eigen::Infinity>();
  if (a == 0 || c == 0) return 0;
  const double q = fused_sum(r.size(), [&](Eigen::Index i) { return (r[i] / a) * (z[i] / c); });
  if (q < 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(q) * std::sqrt(a) * std::sqrt(c);
}

/// A stable 2×2 reflection [c s; s −c] with [c s; s −c][a; b] = [r; 0], r = ‖(a, b)‖ ≥ 0
/// (Golub & Van Loan's stable Givens, as in Choi-Paige-Saunders' SymOrtho).
inline void sym_ortho(double a, double b, double& c, double& s, double& r) {
  const double abs_a = std::abs(a), abs_b = std::abs(b);
  if (b == 0) {
    s = 0;
    r = abs_a;
    c = (a == 0) ? 1.0 : (a > 0 ? 1.0 : -1.0);
  } else if (a == 0) {
    c = 0;
    r = abs_b;
    s = b > 0 ? 1.0 : -1.0;
  } else if (abs_b > abs_a) {
    const double t = a / b;
    s = (b > 0 ? 1.0 : -1.0) / std::sqrt(1.0 + t * t);
    c = s * t;
    r = b / s;
  } else {
    const double t = b / a;
    c = (a > 0 ? 1.0 : -1.0) / std::sqrt(1.0 + t * t);
    s = c * t;
    r = a / c;
  }
}

inline double norm3(double a, double b, double c) {
  const double m = std::max({std::abs(a), std::abs(b), std::abs(c)});
  if (m == 0 || !std::isfinite(m)) return m;
  const double x = a / m, y = b / m, z = c / m;
  return m * std::sqrt(x * x + y * y + z * z);
}

}  // namespace fisherkit::solvers::detail
