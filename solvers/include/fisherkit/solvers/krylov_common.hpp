#pragma once
// What the Krylov solvers (minres_qlp.hpp, cg.hpp) share: the preconditioner and callback types,
// the per-iteration information handed to callbacks, and argument checking.

#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers {

/// Applies M⁻¹ for an SPD preconditioner M: z = M⁻¹ r (z preallocated, never aliases r).
/// An empty function means "no preconditioner"; the solvers then skip the extra vector and pass.
using Preconditioner = std::function<void(ConstVectorRef r, VectorRef z)>;

/// Views any LinearOperator that applies M⁻¹ as a Preconditioner (kept by reference).
template <LinearOperator P>
Preconditioner as_preconditioner(const P& minv) {
  return [&minv](ConstVectorRef r, VectorRef z) { minv.apply(r, z); };
}

/// What a per-iteration callback sees after iteration `iteration` (1-based).
struct IterationInfo {
  int iteration = 0;
  double rnorm =
      0;  ///< the method's residual estimate ‖b − (A + dI) x‖ (M⁻¹-norm if preconditioned)
  double xnorm =
      0;  ///< ‖x‖ (MINRES-QLP: recurred estimate; CG: computed, only when a callback is set)
  double anorm = 0;  ///< estimate of ‖A + dI‖₂ (MINRES-QLP; 0 for CG)
  double acond = 0;  ///< estimate of cond(A + dI) (MINRES-QLP; 0 for CG)
  const Vector& x;   ///< the current iterate (valid during the call only)
};

/// Return true to stop the solve (Status::user_stopped). Called after every iteration.
using IterationCallback = std::function<bool(const IterationInfo&)>;

namespace detail {

/// Misuse is an error: sizes, damping, tolerances and iteration caps are checked up front.
inline void check_krylov_arguments(const char* who, Eigen::Index n, Eigen::Index b_size,
                                   const Vector& x0, double damping, double rtol,
                                   const std::optional<int>& maxit) {
  const std::string w(who);
  if (n <= 0) throw std::invalid_argument(w + ": the operator has size " + std::to_string(n));
  if (b_size != n)
    throw std::invalid_argument(w + ": b has size " + std::to_string(b_size) +
                                " but the operator has size " + std::to_string(n));
  if (x0.size() != 0 && x0.size() != n)
    throw std::invalid_argument(w + ": x0 has size " + std::to_string(x0.size()) +
                                " but the operator has size " + std::to_string(n));
  if (!(damping >= 0) || !std::isfinite(damping))
    throw std::invalid_argument(w + ": damping must be finite and >= 0, got " +
                                std::to_string(damping));
  if (!(rtol >= 0) || !std::isfinite(rtol))
    throw std::invalid_argument(w + ": rtol must be finite and >= 0, got " + std::to_string(rtol));
  if (maxit && *maxit <= 0)
    throw std::invalid_argument(w + ": maxit must be positive, got " + std::to_string(*maxit));
}

/// Resets the statistics of a reused result without releasing the history's storage.
inline void reset_stats(SolveStats& s) {
  std::vector<double> history = std::move(s.residual_history);
  history.clear();
  s = SolveStats{};
  s.residual_history = std::move(history);
}

}  // namespace detail
}  // namespace fisherkit::solvers
