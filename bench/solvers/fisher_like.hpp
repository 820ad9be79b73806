#pragma once
// A seeded random Fisher-like problem for the solver benchmarks: an explicit "Jacobian" J (m × p),
// the damped Fisher operator v ↦ (1/m) Jᵀ(J v) (damping is the solver's shift) and a gradient-like
// right-hand side g = (1/m) Jᵀ e, which lies in range(F) as a real gradient does. Columns of J are
// scaled log-uniformly over two decades so that the spectrum of F spreads like a network's Fisher.
// Sizes of the paper's networks: p = 450 (m = 256), 4803 (m = 384), 35716 (m = 512).

#include "fisherkit/solvers/linear_operator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

namespace fisherkit::bench {

using solvers::ConstVectorRef;
using solvers::Matrix;
using solvers::Vector;
using solvers::VectorRef;

/// The paper's (p, m) pairs: CartPole 4-64-2, Acrobot 6-64-64-3, LunarLander 8-256-128-4, m = 128 ×
/// actions.
struct PaperSize {
  Eigen::Index p, m;
};
inline constexpr PaperSize kPaperSizes[] = {{450, 256}, {4803, 384}, {35716, 512}};

inline Eigen::Index paper_rows_for(Eigen::Index p) {
  for (const auto& s : kPaperSizes)
    if (s.p == p) return s.m;
  throw std::invalid_argument(
      "paper_rows_for: p is not one of the paper's sizes (450, 4803, 35716)");
}

struct FisherLikeProblem {
  Matrix J;  ///< m × p
  Vector g;  ///< right-hand side, size p
  Eigen::Index rows() const { return J.rows(); }
  Eigen::Index cols() const { return J.cols(); }
};

/// J_ij = c_j z_ij with z ~ N(0, 1) and c_j = 10^(−2 u_j), u_j ~ U(0, 1); g = (1/m) Jᵀ e, e ~ N(0,
/// 1).
inline FisherLikeProblem make_fisher_like(Eigen::Index m, Eigen::Index p, std::mt19937_64& rng) {
  if (m <= 0 || p <= 0) throw std::invalid_argument("make_fisher_like: m and p must be positive");
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FisherLikeProblem prob;
  prob.J.resize(m, p);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double c = std::pow(10.0, -2.0 * unit(rng));
    for (Eigen::Index i = 0; i < m; ++i) prob.J(i, j) = c * normal(rng);
  }
  Vector e(m);
  for (Eigen::Index i = 0; i < m; ++i) e(i) = normal(rng);
  prob.g.noalias() = prob.J.transpose() * e;
  prob.g /= static_cast<double>(m);
  return prob;
}

/// v ↦ (1/m) Jᵀ (J v) with an explicit J (kept by reference); one m-vector of scratch.
class FisherLikeOperator {
 public:
  explicit FisherLikeOperator(const Matrix& j)
      : j_(&j), u_(j.rows()), inv_m_(1.0 / static_cast<double>(j.rows())) {}
  Eigen::Index size() const { return j_->cols(); }
  void apply(ConstVectorRef x, VectorRef y) const {
    u_.noalias() = (*j_) * x;
    u_ *= inv_m_;  // scale the short vector, not the long one
    y.noalias() = j_->transpose() * u_;
  }

 private:
  const Matrix* j_;
  mutable Vector u_;
  double inv_m_;
};

/// The exact damped step x* = ((1/m) JᵀJ + d I)⁻¹ g for d > 0, through the m × m Gram system
/// (Woodbury): x* = (g − Jᵀ (J Jᵀ + m d I)⁻¹ J g) / d. Ground truth for the angle counters.
class ExactFisherStep {
 public:
  explicit ExactFisherStep(const Matrix& j) : j_(&j) {
    gram_.setZero(j.rows(), j.rows());
    gram_.selfadjointView<Eigen::Lower>().rankUpdate(j);
  }
  Vector solve(ConstVectorRef g, double d) const {
    if (!(d > 0)) throw std::invalid_argument("ExactFisherStep::solve: needs damping d > 0");
    const auto m = static_cast<double>(j_->rows());
    Matrix k = gram_;
    k.diagonal().array() += m * d;
    Eigen::LLT<Matrix, Eigen::Lower> llt(k);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("ExactFisherStep: Gram Cholesky failed");
    const Vector jg = (*j_) * g;
    const Vector t = llt.solve(jg);
    return (g - j_->transpose() * t) / d;
  }

 private:
  const Matrix* j_;
  Matrix gram_;  // lower triangle of J Jᵀ
};

/// Angle (radians) between a computed step and the exact one; 2·atan2(‖â − b̂‖, ‖â + b̂‖) stays
/// accurate for tiny angles, where acos of the cosine loses half the digits.
inline double angle_between(ConstVectorRef a, ConstVectorRef b) {
  const double ia = 1.0 / a.norm(), ib = 1.0 / b.norm();
  double minus = 0, plus = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double u = a[i] * ia, v = b[i] * ib;
    minus += (u - v) * (u - v);
    plus += (u + v) * (u + v);
  }
  return 2.0 * std::atan2(std::sqrt(minus), std::sqrt(plus));
}

}  // namespace fisherkit::bench
