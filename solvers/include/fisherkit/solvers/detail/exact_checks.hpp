#pragma once
// Input checks, timing and the pivot threshold shared by the exact (direct) solvers.

#include "fisherkit/solvers/solve_result.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers::detail {

/// Damping must be a finite, non-negative shift.
inline void require_damping(double damping, const char* solver) {
  if (!std::isfinite(damping) || damping < 0) {
    throw std::invalid_argument(std::string(solver) + ": damping must be finite and >= 0, got " +
                                std::to_string(damping));
  }
}

inline void require_size(Eigen::Index got, Eigen::Index want, const char* solver,
                         const char* what) {
  if (got != want) {
    throw std::invalid_argument(std::string(solver) + ": " + what + " has size " +
                                std::to_string(got) + ", expected " + std::to_string(want));
  }
}

inline void require_square(const Matrix& a, const char* solver) {
  if (a.rows() != a.cols()) {
    throw std::invalid_argument(std::string(solver) + ": the matrix is " +
                                std::to_string(a.rows()) + " x " + std::to_string(a.cols()) +
                                ", expected square");
  }
}

/// The threshold below which a pivot counts as zero: n · eps · scale, where scale is the largest
/// entry magnitude of the (shifted) matrix. Rounding in an n-step elimination of a singular matrix
/// leaves pivots of order n · eps · ‖A‖ at most, while a nonsingular matrix with cond(A) ≪ 1/(n
/// eps) keeps every pivot well above it.
inline double pivot_tolerance(Eigen::Index n, double scale) {
  return static_cast<double>(n) * std::numeric_limits<double>::epsilon() * scale;
}

/// Fills a result for a numerical failure: x is set to NaN so it can never pass for a solution.
inline SolveResult failure(Eigen::Index n, Status status, std::string message) {
  SolveResult r;
  r.x = Vector::Constant(n, std::numeric_limits<double>::quiet_NaN());
  r.status = status;
  r.message = std::move(message);
  return r;
}

inline SolveResult zero_solution(Eigen::Index n) {
  SolveResult r;
  r.x = Vector::Zero(n);
  r.status = Status::zero_rhs;
  r.message = "b = 0: x = 0";
  r.stats.true_residual_norm = 0;
  return r;
}

/// A double for a message: %.3g (std::to_string would print a tiny pivot as 0.000000).
inline std::string format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace fisherkit::solvers::detail
