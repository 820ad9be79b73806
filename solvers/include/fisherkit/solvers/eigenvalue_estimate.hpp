#pragma once
// The value the λmax estimators (power iteration, Lanczos, Rayleigh-quotient ascent) return.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cstdint>
#include <random>
#include <string>

namespace fisherkit::solvers {

struct EigenvalueEstimate {
  double value = 0;                        ///< the estimate of λmax
  bool converged = false;                  ///< the method's own stopping test was met
  Status status = Status::max_iterations;  ///< solved_rtol when converged; non_finite; ...
  std::string message;
  int iterations = 0;
  std::int64_t operator_applications = 0;
  double residual_norm = -1;  ///< ‖A v − value v‖ for the returned unit vector (−1: not computed)
  double seconds = 0;
  Vector vector;  ///< the unit vector the estimate belongs to
};

namespace detail {

/// A standard-normal start vector drawn from the caller's engine, normalised.
inline Vector random_unit_vector(Eigen::Index n, std::mt19937_64& engine) {
  std::normal_distribution<double> normal;
  Vector v(n);
  for (auto& x : v) x = normal(engine);
  const double norm = v.norm();
  if (norm > 0) v /= norm;
  return v;
}

inline void require_positive_operator_size(Eigen::Index n, const char* method) {
  if (n < 1) throw std::invalid_argument(std::string(method) + ": the operator has size 0");
}

}  // namespace detail
}  // namespace fisherkit::solvers
