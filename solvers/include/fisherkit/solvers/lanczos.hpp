#pragma once
// Lanczos with full reorthogonalisation for the extreme eigenvalues of a symmetric operator.
// Each step applies the operator once and extends the orthonormal Krylov basis V_k; every new
// vector is orthogonalised against all of V_k twice (classical Gram-Schmidt, "twice is enough"),
// so the Ritz values carry no spurious copies and stay accurate to working precision. The basis
// costs n · max_iterations doubles.
//
// Convergence: for a Ritz pair (θ_i, V_k s_i) of the tridiagonal T_k the eigen-residual is
// β_k |e_kᵀ s_i|, which bounds the distance from θ_i to an eigenvalue of A. The method stops when
// the bounds for both θ_min and θ_max are <= tolerance · max|θ|, or when β_k vanishes (the Krylov
// space is invariant: its Ritz values are exact eigenvalues).

#include "fisherkit/solvers/eigenvalue_estimate.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fisherkit::solvers {

struct LanczosOptions {
  double tolerance = 1e-10;  ///< relative residual bound for λmin and λmax (> 0)
  int max_iterations = 0;    ///< Krylov dimension cap; <= 0 selects min(n, 300)
};

struct LanczosResult {
  Vector ritz_values;  ///< eigenvalues of T_k, ascending
  double lambda_min = 0;
  double lambda_max = 0;
  double lambda_min_residual = -1;  ///< residual bounds of the two extreme Ritz pairs
  double lambda_max_residual = -1;
  bool converged = false;
  Status status = Status::max_iterations;  ///< solved_rtol, max_iterations or non_finite
  std::string message;
  int iterations = 0;
  std::int64_t operator_applications = 0;
  double seconds = 0;
};

/// Starts from a standard-normal vector drawn from `engine`.
template <LinearOperator Op>
LanczosResult lanczos(const Op& op, std::mt19937_64& engine, LanczosOptions options = {}) {
  detail::Stopwatch clock;
  const Eigen::Index n = op.size();
  detail::require_positive_operator_size(n, "lanczos");
  if (!(options.tolerance > 0)) throw std::invalid_argument("lanczos: tolerance must be > 0");
  const Eigen::Index cap = options.max_iterations > 0
                               ? std::min<Eigen::Index>(options.max_iterations, n)
                               : std::min<Eigen::Index>(n, 300);
  LanczosResult r;
  Matrix basis(n, cap);
  basis.col(0) = detail::random_unit_vector(n, engine);
  std::vector<double> alpha, beta;
  Vector w(n), h(cap);
  Eigen::SelfAdjointEigenSolver<Matrix> tridiagonal;
  Eigen::Index next_check = 1;
  double tnorm = 0;  // the largest row sum of |T_k|, an upper bound of ‖A‖₂ on the Krylov space
  for (Eigen::Index j = 0; j < cap; ++j) {
    op.apply(basis.col(j), w);
    ++r.operator_applications;
    r.iterations = static_cast<int>(j + 1);
    if (!w.allFinite()) {
      r.status = Status::non_finite;
      r.message = "lanczos: the operator returned a non-finite entry";
      r.lambda_min = r.lambda_max = std::numeric_limits<double>::quiet_NaN();
      r.seconds = clock.seconds();
      return r;
    }
    double a = basis.col(j).dot(w);
    w -= a * basis.col(j);
    if (j > 0) w -= beta.back() * basis.col(j - 1);
    for (int pass = 0; pass < 2; ++pass) {
      auto coefficients = h.head(j + 1);
      coefficients.noalias() = basis.leftCols(j + 1).transpose() * w;
      w.noalias() -= basis.leftCols(j + 1) * coefficients;
      a += coefficients[j];
    }
    alpha.push_back(a);
    const double b = w.norm();
    const Eigen::Index k = j + 1;
    tnorm = std::max(tnorm, std::abs(a) + b + (j > 0 ? beta.back() : 0.0));
    const bool invariant = b <= std::numeric_limits<double>::epsilon() * tnorm;
    if (k == next_check || invariant || k == cap) {
      next_check = k + std::max<Eigen::Index>(1, k / 10);
      Vector diagonal = Eigen::Map<const Vector>(alpha.data(), k);
      Vector sub = Eigen::Map<const Vector>(beta.data(), k - 1);
      tridiagonal.computeFromTridiagonal(diagonal, sub, Eigen::ComputeEigenvectors);
      r.ritz_values = tridiagonal.eigenvalues();
      r.lambda_min = r.ritz_values[0];
      r.lambda_max = r.ritz_values[k - 1];
      r.lambda_min_residual = b * std::abs(tridiagonal.eigenvectors()(k - 1, 0));
      r.lambda_max_residual = b * std::abs(tridiagonal.eigenvectors()(k - 1, k - 1));
      const double scale = std::max(std::abs(r.lambda_min), std::abs(r.lambda_max));
      if (invariant || (r.lambda_min_residual <= options.tolerance * scale &&
                        r.lambda_max_residual <= options.tolerance * scale)) {
        r.converged = true;
        break;
      }
    }
    if (k == cap) break;
    beta.push_back(b);
    basis.col(k) = w / b;
  }
  r.status = r.converged ? Status::solved_rtol : Status::max_iterations;
  r.message = r.converged ? "lanczos: converged" : "lanczos: iteration cap reached";
  r.seconds = clock.seconds();
  return r;
}

}  // namespace fisherkit::solvers
