#pragma once
// Power iteration for the largest-magnitude eigenvalue of a symmetric operator (λmax of a PSD
// Fisher matrix). Each step applies the operator once: w = A v, θ = vᵀw (the Rayleigh quotient),
// and stops when the eigen-residual ‖w − θ v‖ <= tolerance · |θ|; for a symmetric A that bounds
// the distance from θ to an eigenvalue by tolerance · |θ|, and the Rayleigh quotient is far more
// accurate still (error ~ ‖r‖² / gap).

#include "fisherkit/solvers/eigenvalue_estimate.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers {

struct PowerIterationOptions {
  double tolerance = 1e-6;    ///< relative eigen-residual at which to stop (> 0)
  int max_iterations = 1000;  ///< operator applications allowed (> 0)
};

/// Starts from a standard-normal vector drawn from `engine`. Status solved_rtol when converged,
/// max_iterations otherwise, non_finite when the operator returns NaN or Inf.
template <LinearOperator Op>
EigenvalueEstimate power_iteration(const Op& op, std::mt19937_64& engine,
                                   PowerIterationOptions options = {}) {
  detail::Stopwatch clock;
  const Eigen::Index n = op.size();
  detail::require_positive_operator_size(n, "power_iteration");
  if (!(options.tolerance > 0))
    throw std::invalid_argument("power_iteration: tolerance must be > 0");
  if (options.max_iterations < 1) {
    throw std::invalid_argument("power_iteration: max_iterations must be > 0");
  }
  EigenvalueEstimate e;
  Vector v = detail::random_unit_vector(n, engine);
  Vector w(n);
  for (int k = 1; k <= options.max_iterations; ++k) {
    op.apply(v, w);
    ++e.operator_applications;
    e.iterations = k;
    if (!w.allFinite()) {
      e.status = Status::non_finite;
      e.message = "power_iteration: the operator returned a non-finite entry";
      e.value = std::numeric_limits<double>::quiet_NaN();
      e.seconds = clock.seconds();
      return e;
    }
    const double theta = v.dot(w);
    e.value = theta;
    e.residual_norm = (w - theta * v).norm();
    e.vector = v;
    if (e.residual_norm <= options.tolerance * std::abs(theta)) {
      e.converged = true;
      break;
    }
    v = w / w.norm();  // w != 0 here: A v = 0 gives θ = 0 and a zero residual, stopping above
  }
  e.status = e.converged ? Status::solved_rtol : Status::max_iterations;
  e.message = e.converged ? "power_iteration: converged" : "power_iteration: iteration cap reached";
  e.seconds = clock.seconds();
  return e;
}

}  // namespace fisherkit::solvers
