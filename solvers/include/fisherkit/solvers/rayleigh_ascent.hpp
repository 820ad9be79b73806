#pragma once
// The paper's Appendix C λmax estimate (Knight & Lerner 2018, Algorithm 2): gradient ascent on the
// Rayleigh quotient R(v) = v̂ᵀ A v̂, v̂ = v / ‖v‖, from a random start:
//   Δv = ∇R(v) = 2 (A v̂ − R v̂) / ‖v‖,   v ← v + step · Δv,
// for up to max_steps steps, returning R of the final v. The paper's early stop reads
// "if ‖Δv‖² > c then break", which stops on the first *large* step and returns an unconverged
// estimate; it is inverted here as intended: stop when ‖Δv‖² < c (c = 0.001). Note that the test is
// not scale-free (‖Δv‖ grows with ‖A‖ and shrinks with ‖v‖); it is kept as the paper has it so the
// study can set it against power iteration and Lanczos.

#include "fisherkit/solvers/eigenvalue_estimate.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace fisherkit::solvers {

struct RayleighAscentOptions {
  double step = 0.0005;           ///< the paper's learning rate (> 0)
  int max_steps = 10000;          ///< the paper's cap (> 0)
  double stop_threshold = 0.001;  ///< c: stop when ‖Δv‖² < c (>= 0; 0 runs all steps)
};

/// Status solved_rtol when the early stop fired, max_iterations when the cap was reached,
/// non_finite for a NaN or Inf from the operator. Operator applications = steps + 1 (the final
/// Rayleigh quotient).
template <LinearOperator Op>
EigenvalueEstimate rayleigh_ascent(const Op& op, std::mt19937_64& engine,
                                   RayleighAscentOptions options = {}) {
  detail::Stopwatch clock;
  const Eigen::Index n = op.size();
  detail::require_positive_operator_size(n, "rayleigh_ascent");
  if (!(options.step > 0) || !std::isfinite(options.step)) {
    throw std::invalid_argument("rayleigh_ascent: step must be finite and > 0");
  }
  if (options.max_steps < 1) throw std::invalid_argument("rayleigh_ascent: max_steps must be > 0");
  if (!(options.stop_threshold >= 0)) {
    throw std::invalid_argument("rayleigh_ascent: stop_threshold must be >= 0");
  }
  EigenvalueEstimate e;
  Vector v = detail::random_unit_vector(n, engine);
  Vector unit(n), av(n), gradient(n);
  auto non_finite = [&] {
    e.status = Status::non_finite;
    e.message = "rayleigh_ascent: the operator returned a non-finite entry";
    e.value = std::numeric_limits<double>::quiet_NaN();
    e.seconds = clock.seconds();
    return e;
  };
  for (int k = 1; k <= options.max_steps; ++k) {
    const double vnorm = v.norm();
    unit = v / vnorm;
    op.apply(unit, av);
    ++e.operator_applications;
    if (!av.allFinite()) return non_finite();
    const double quotient = unit.dot(av);
    gradient = (2.0 / vnorm) * (av - quotient * unit);
    v += options.step * gradient;
    e.iterations = k;
    if (gradient.squaredNorm() < options.stop_threshold) {
      e.converged = true;
      break;
    }
  }
  unit = v / v.norm();
  op.apply(unit, av);
  ++e.operator_applications;
  if (!av.allFinite()) return non_finite();
  e.value = unit.dot(av);
  e.residual_norm = (av - e.value * unit).norm();
  e.vector = unit;
  e.status = e.converged ? Status::solved_rtol : Status::max_iterations;
  e.message = e.converged ? "rayleigh_ascent: stopped on ||dv||^2 < c"
                          : "rayleigh_ascent: step cap reached";
  e.seconds = clock.seconds();
  return e;
}

}  // namespace fisherkit::solvers
