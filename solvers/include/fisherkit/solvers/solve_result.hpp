#pragma once
// The value every solver returns: x, a status, a human message and the statistics.
// Numerical failure is a status; misuse (bad shapes, negative damping) throws
// std::invalid_argument.

#include "fisherkit/solvers/linear_operator.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::solvers {

enum class Status {
  zero_rhs,               ///< b = 0: x = 0 after 0 iterations (MINRES-QLP flag 0)
  eigenvector,            ///< b (and x) is an eigenvector of A + d I (flags -1 and 5)
  solved_rtol,            ///< Ax = b to the requested rtol (flag 1); dense exact solves too
  solved_eps,             ///< Ax = b to machine precision (flag 3)
  least_squares_rtol,     ///< minimum-length least-squares solution to rtol (flag 2)
  least_squares_eps,      ///< minimum-length least-squares solution to eps (flag 4)
  approximate,            ///< x solves the method's model of A + d I exactly (K-FAC), not A + d I
  xnorm_limit,            ///< ‖x‖ reached maxxnorm (flag 6)
  acond_limit,            ///< the condition estimate reached Acondlim (flag 7)
  max_iterations,         ///< iteration cap reached (flag 8)
  singular,               ///< the system appears exactly singular (flag 9; Gauss-Jordan pivot)
  not_positive_definite,  ///< Cholesky met a non-positive pivot
  nonpositive_curvature,  ///< CG met pᵀ(A + d I)p ≤ 0
  breakdown,              ///< CG or Lanczos broke down before converging
  user_stopped,           ///< the per-iteration callback asked to stop
  non_finite,             ///< NaN or Inf in the matrix, the rhs or an operator's output
};

constexpr std::string_view to_string(Status s) {
  switch (s) {
    case Status::zero_rhs: return "zero_rhs";
    case Status::eigenvector: return "eigenvector";
    case Status::solved_rtol: return "solved_rtol";
    case Status::solved_eps: return "solved_eps";
    case Status::least_squares_rtol: return "least_squares_rtol";
    case Status::least_squares_eps: return "least_squares_eps";
    case Status::approximate: return "approximate";
    case Status::xnorm_limit: return "xnorm_limit";
    case Status::acond_limit: return "acond_limit";
    case Status::max_iterations: return "max_iterations";
    case Status::singular: return "singular";
    case Status::not_positive_definite: return "not_positive_definite";
    case Status::nonpositive_curvature: return "nonpositive_curvature";
    case Status::breakdown: return "breakdown";
    case Status::user_stopped: return "user_stopped";
    case Status::non_finite: return "non_finite";
  }
  return "unknown";
}

/// True when x is a solution: exact, to tolerance, minimum-length least squares, b = 0, or an
/// eigenvector right-hand side (x = b / λ is then exact) — or, for an approximate method
/// (MethodInfo::approximate), the step it promises: the exact solution of its model of A + d I,
/// which is what a caller of such a method asked for.
constexpr bool found_solution(Status s) {
  switch (s) {
    case Status::zero_rhs:
    case Status::eigenvector:
    case Status::solved_rtol:
    case Status::solved_eps:
    case Status::least_squares_rtol:
    case Status::least_squares_eps:
    case Status::approximate: return true;
    default: return false;
  }
}

struct SolveStats {
  int iterations = 0;         ///< total iterations (MINRES + QLP for MINRES-QLP)
  int minres_iterations = 0;  ///< MINRES-QLP only
  int qlp_iterations = 0;     ///< MINRES-QLP only
  std::int64_t operator_applications = 0;
  double rnorm = 0;                ///< ‖b − (A + dI) x‖ as the method estimates it
  double arnorm = 0;               ///< ‖(A + dI) r‖ (MINRES-QLP)
  double xnorm = 0;                ///< ‖x‖
  double anorm = 0;                ///< estimate of ‖A + dI‖₂
  double acond = 0;                ///< estimate of cond(A + dI)
  double true_residual_norm = -1;  ///< ‖b − (A + dI) x‖ recomputed at exit (−1: not computed)
  double seconds = 0;              ///< wall time of the solve
  std::vector<double> residual_history;  ///< ‖r_k‖ for k = 0..iterations, when requested
};

struct SolveResult {
  Vector x;
  Status status = Status::max_iterations;
  std::string message;
  SolveStats stats;

  bool ok() const { return found_solution(status); }
};

}  // namespace fisherkit::solvers
