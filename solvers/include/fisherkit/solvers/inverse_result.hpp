#pragma once
// What the explicit-inverse methods (gauss_jordan.hpp, lapack_inverse.hpp) return, the frame of
// checks and failures around their elimination, and the solve x = (A + d I)⁻¹ b they share.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace fisherkit::solvers {

struct InverseResult {
  Matrix inverse;  ///< (A + d I)⁻¹ when ok(); NaN otherwise
  Status status = Status::solved_rtol;
  std::string message;
  double seconds = 0;
  bool ok() const { return status == Status::solved_rtol; }
};

namespace detail {

/// A failed elimination: its status and message.
struct InversionFailure {
  Status status;
  std::string message;
};

/// "<solver>: A + d I is singular (pivot … in column … is <= n * eps * max|A + d I| = …)".
inline std::string singular_pivot_message(const char* solver, double pivot, Eigen::Index column,
                                          double tolerance) {
  return std::string(solver) + ": A + d I is singular (pivot " + format(pivot) + " in column " +
         std::to_string(column) + " is <= n * eps * max|A + d I| = " + format(tolerance) + ")";
}

/// (A + d I)⁻¹ into result.inverse by eliminate(m, tolerance), which inverts m = A + d I in place
/// and returns std::nullopt, or the failure it met. The frame: the checks (square A, damping;
/// misuse throws std::invalid_argument naming `solver`), non-finite A, the pivot tolerance
/// n · eps · max|A + d I| (pivot_tolerance), an inverse that overflowed, the timing, and on
/// failure an inverse of NaN. Statuses: solved_rtol, non_finite, and the eliminator's failures.
template <class Eliminate>
void damped_inverse(const char* solver, const Matrix& a, double damping, InverseResult& result,
                    Eliminate eliminate) {
  Stopwatch clock;
  require_square(a, solver);
  require_damping(damping, solver);
  const Eigen::Index n = a.rows();
  auto finish = [&](Status status, std::string message) {
    if (status != Status::solved_rtol)
      result.inverse.setConstant(n, n, std::numeric_limits<double>::quiet_NaN());
    result.status = status;
    result.message = std::move(message);
    result.seconds = clock.seconds();
  };
  if (!a.allFinite())
    return finish(Status::non_finite,
                  std::string(solver) + ": the matrix A has a non-finite entry");
  Matrix& m = result.inverse;
  m = a;
  m.diagonal().array() += damping;
  const double tolerance = pivot_tolerance(n, n > 0 ? m.cwiseAbs().maxCoeff() : 0.0);
  if (std::optional<InversionFailure> failed = eliminate(m, tolerance))
    return finish(failed->status, std::move(failed->message));
  if (!m.allFinite())
    return finish(Status::non_finite, std::string(solver) + ": the inverse overflowed");
  finish(Status::solved_rtol, std::string(solver) + ": inverted");
}

/// x = (A + d I)⁻¹ b with the inverse that invert(a, d, work) writes into `work` (its storage
/// reused when the size repeats); when want_inverse is false and b = 0 nothing is inverted.
/// Statuses: solved_rtol, zero_rhs, the inverter's failures, non_finite (naming A or b). Misuse
/// (shapes, d) throws std::invalid_argument naming `solver`.
template <class Invert>
SolveResult solve_with_inverse(const char* solver, const Matrix& a, ConstVectorRef b,
                               double damping, InverseResult& work, bool want_inverse,
                               Invert invert) {
  Stopwatch clock;
  require_square(a, solver);
  require_size(b.size(), a.rows(), solver, "the right-hand side b");
  require_damping(damping, solver);
  SolveResult r;
  if (!a.allFinite()) {
    r = failure(a.rows(), Status::non_finite,
                std::string(solver) + ": the matrix A has a non-finite entry");
  } else if (!b.allFinite()) {
    r = failure(a.rows(), Status::non_finite,
                std::string(solver) + ": the right-hand side b has a non-finite entry");
  } else if (b.isZero(0) && !want_inverse) {
    r = zero_solution(a.rows());
  } else {
    invert(a, damping, work);
    if (!work.ok()) {
      r = failure(a.rows(), work.status, work.message);
    } else if (b.isZero(0)) {
      r = zero_solution(a.rows());
    } else {
      r.x.noalias() = work.inverse * b;
      r.status = Status::solved_rtol;
      r.message = std::string(solver) + ": solved with the explicit inverse";
      r.stats.iterations = 1;
      r.stats.xnorm = r.x.norm();
    }
  }
  r.stats.seconds = clock.seconds();
  return r;
}

/// The same with a workspace of its own; `inverse`, when given, receives the inverse.
template <class Invert>
SolveResult solve_with_inverse(const char* solver, const Matrix& a, ConstVectorRef b,
                               double damping, Matrix* inverse, Invert invert) {
  InverseResult work;
  SolveResult r = solve_with_inverse(solver, a, b, damping, work, inverse != nullptr, invert);
  if (inverse != nullptr) *inverse = std::move(work.inverse);
  return r;
}

}  // namespace detail
}  // namespace fisherkit::solvers
