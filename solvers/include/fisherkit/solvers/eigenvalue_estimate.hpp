#pragma once
// The value the λmax estimators (power iteration, Lanczos, Rayleigh-quotient ascent) return.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cmath>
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

/// Standard normal draws by Marsaglia's polar method on the top 53 bits of each engine output.
/// std::normal_distribution is not used because its numbers differ between standard libraries,
/// so the estimators' start vectors (and bench_inversion's eigen.csv) would too. This is the same
/// unit mapping as fisherkit::random's, written here because solvers depends on nothing of ours.
class PortableNormal {
 public:
  explicit PortableNormal(std::mt19937_64& engine) : engine_(engine) {}

  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0, v = 0, s = 0;
    do {
      u = 2 * unit() - 1;
      v = 2 * unit() - 1;
      // Both squares are stored before the sum, so that no build contracts them into an FMA
      // and the draws are the same native or portable.
      const volatile double uu = u * u, vv = v * v;
      s = uu + vv;
    } while (s >= 1 || s == 0);
    const double scale = std::sqrt(-2 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

 private:
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  std::mt19937_64& engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

/// A standard-normal start vector drawn from the caller's engine, normalised.
inline Vector random_unit_vector(Eigen::Index n, std::mt19937_64& engine) {
  PortableNormal normal(engine);
  Vector v(n);
  for (auto& x : v) x = normal();
  const double norm = v.norm();
  if (norm > 0) v /= norm;
  return v;
}

inline void require_positive_operator_size(Eigen::Index n, const char* method) {
  if (n < 1) throw std::invalid_argument(std::string(method) + ": the operator has size 0");
}

}  // namespace detail
}  // namespace fisherkit::solvers
