#pragma once
// What the Krylov solvers (minres_qlp.hpp, cg.hpp) share: the preconditioner and callback types,
// the per-iteration information handed to callbacks, and (in `detail`) the parts of a solve that do
// not depend on the method: argument checking, the bookkeeping of a solve (clock, operator count,
// how it ends), the prologue (non-finite input, b = 0), the warm-start residual r0 = b − (A + dI)
// x0 and its test, the preconditioner's first application, the direct residual at exit, and the
// statuses and messages of the stops both methods share.

#include "fisherkit/solvers/detail/vector_kernels.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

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

/// One Krylov solve's bookkeeping: the clock (started on construction), the count of operator
/// applications, and the end of the solve: status, message, count and wall time into the result.
class KrylovSolve {
 public:
  explicit KrylovSolve(SolveResult& result) : result_(result) {}

  /// Applies the operator to exactly the vectors given, counting the application.
  template <LinearOperator Op, class X, class Y>
  void apply(const Op& op, X& x, Y& y) {
    op.apply(x, y);
    ++applications;
  }

  void finish(Status s, const char* text) {
    result_.status = s;
    result_.message.assign(text);
    result_.stats.operator_applications = applications;
    result_.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }

  std::int64_t applications = 0;

 private:
  SolveResult& result_;
  std::chrono::steady_clock::time_point t_start_ = std::chrono::steady_clock::now();
};

/// The stops both methods share, with their statuses and messages.
enum class KrylovStop {
  operator_non_finite,        ///< NaN or Inf in an operator output during the iterations
  preconditioner_non_finite,  ///< NaN or Inf in a preconditioner output during the iterations
  max_iterations,             ///< the iteration cap
  user,                       ///< the callback asked to stop
};

inline Status status_of(KrylovStop stop) {
  switch (stop) {
    case KrylovStop::operator_non_finite:
    case KrylovStop::preconditioner_non_finite: return Status::non_finite;
    case KrylovStop::max_iterations: return Status::max_iterations;
    case KrylovStop::user: return Status::user_stopped;
  }
  return Status::max_iterations;
}

/// The message of a shared stop at (1-based) `iteration`; `buffer` holds it when it has a number.
template <std::size_t N>
const char* message_of(KrylovStop stop, int iteration, char (&buffer)[N]) {
  switch (stop) {
    case KrylovStop::operator_non_finite:
      std::snprintf(buffer, N, "operator output is not finite at iteration %d", iteration);
      return buffer;
    case KrylovStop::preconditioner_non_finite:
      std::snprintf(buffer, N, "preconditioner output is not finite at iteration %d", iteration);
      return buffer;
    case KrylovStop::max_iterations: return "the iteration limit was reached";
    case KrylovStop::user: return "stopped by the callback";
  }
  return "";
}

/// Messages of the ends before the first iteration and at the exit check (both methods).
inline constexpr const char* kOperatorNotFiniteAtStart =
    "operator output is not finite at iteration 0";
inline constexpr const char* kOperatorNotFiniteAtExit =
    "operator output is not finite at the exit residual check";
inline constexpr const char* kWarmStartSatisfies =
    "the warm start x0 already satisfies ||b - (A + dI) x0|| <= rtol ||b||";
inline constexpr const char* kZeroSatisfies =
    "x = 0 already satisfies ||b - (A + dI) x|| <= rtol ||b|| (rtol >= 1: b itself meets the test)";

/// The prologue of every Krylov solve: sizes x, resets the statistics (keeping the history's
/// storage, reserved for `maxit` + 1 entries when recorded) and the message, then ends the solve
/// when b or x0 is not finite (x = 0, Status::non_finite) or b = 0 (x = 0, Status::zero_rhs, even
/// with x0). Returns ‖b‖, or nothing when the solve has ended.
inline std::optional<double> begin_solve(ConstVectorRef b, const Vector& x0, bool record_history,
                                         int maxit, std::size_t message_capacity,
                                         SolveResult& result, KrylovSolve& solve) {
  Vector& x = result.x;
  x.resize(b.size());
  reset_stats(result.stats);
  std::vector<double>& hist = result.stats.residual_history;
  if (record_history) hist.reserve(static_cast<std::size_t>(maxit) + 1);
  result.message.reserve(message_capacity);

  if (!b.allFinite()) {
    x.setZero();
    solve.finish(Status::non_finite, "right-hand side b is not finite");
    return std::nullopt;
  }
  if (x0.size() != 0 && !x0.allFinite()) {
    x.setZero();
    solve.finish(Status::non_finite, "warm start x0 is not finite");
    return std::nullopt;
  }
  const double bnorm = norm_of(b);
  if (bnorm == 0) {
    x.setZero();
    if (record_history) hist.push_back(0.0);
    solve.finish(Status::zero_rhs, "b = 0: the exact solution is x = 0");
    return std::nullopt;
  }
  return bnorm;
}

/// r = b − ax − d x in one pass, given ax = A x; r may be ax itself. Returns ‖r‖² (four partial
/// sums, see vector_kernels.hpp): not finite when ax is not.
inline double shifted_residual(ConstVectorRef b, const Vector& ax, const Vector& x, double d,
                               Vector& r) {
  const double* bp = b.data();
  const double* axp = ax.data();
  const double* xp = x.data();
  double* rp = r.data();
  return fused_sum(b.size(), [&](Eigen::Index i) {
    const double t = bp[i] - axp[i] - d * xp[i];
    rp[i] = t;
    return t * t;
  });
}

/// The warm start: x = x0 and r0 = b − (A + dI) x0 into r (one application, A x0 into `ax`).
/// Returns ‖r0‖ (see norm_from_sum_of_squares); when it is not finite the caller ends the solve
/// (kOperatorNotFiniteAtStart).
template <LinearOperator Op>
double warm_start_residual(const Op& op, ConstVectorRef b, const Vector& x0, double d, Vector& x,
                           Vector& ax, Vector& r, KrylovSolve& solve) {
  x = x0;
  solve.apply(op, x, ax);
  return norm_from_sum_of_squares(shifted_residual(b, ax, x, d, r), r);
}

/// The test before the first iteration: when ‖r0‖ ≤ rtol ‖b‖ the solve ends with x as it is (x0,
/// or 0 without a warm start, where r0 = b and the test holds for rtol ≥ 1) after 0 iterations,
/// solved_eps when r0 = 0 and solved_rtol otherwise. Returns whether it ended.
inline bool start_meets_rtol(double r0norm, double rtol, double bnorm, bool warm,
                             SolveResult& result, KrylovSolve& solve) {
  if (!(r0norm <= rtol * bnorm)) return false;
  result.stats.true_residual_norm = r0norm;
  result.stats.xnorm = norm_of(result.x);
  solve.finish(r0norm == 0 ? Status::solved_eps : Status::solved_rtol,
               warm ? kWarmStartSatisfies : kZeroSatisfies);
  return true;
}

/// rᵀM⁻¹r at the start, as summed (CG's ρ₀) and as a norm √(rᵀM⁻¹r) that is right also where
/// the sum over- or underflows (MINRES-QLP's β₁).
struct PreconditionedStart {
  double q;
  double norm;
};

/// The preconditioner's first application: z = M⁻¹ r and rᵀz. Ends the solve when rᵀz is not
/// finite (non_finite) or not positive (breakdown: M is not positive definite); returns it, or
/// nothing when the solve has ended.
inline std::optional<PreconditionedStart> precondition_start(const Preconditioner& minv,
                                                             const Vector& r, Vector& z,
                                                             KrylovSolve& solve) {
  minv(r, z);
  if (!z.allFinite()) {
    solve.finish(Status::non_finite, "preconditioner output is not finite at iteration 0");
    return std::nullopt;
  }
  const double q = r.dot(z);
  const double norm = exact_sum_of_squares(q) ? std::sqrt(q) : sqrt_dot_scaled(r, z);
  if (!(norm > 0)) {  // NaN: rᵀM⁻¹r < 0
    solve.finish(Status::breakdown,
                 "the preconditioner is not positive definite (r'M^-1 r <= 0 at iteration 0)");
    return std::nullopt;
  }
  return PreconditionedStart{q, norm};
}

/// The power of two k that brings ‖b‖ (finite, > 0: begin_solve's) to about 1 when it lies
/// outside [2^-256, 2^256], where recurrences on rᵀr (CG's) would over- or underflow within a
/// solve; 0 otherwise.
inline int rescale_exponent(double bnorm) {
  int e = 0;
  std::frexp(bnorm, &e);  // bnorm = f 2^e, f in [0.5, 1)
  return (e < -256 || e > 256) ? -e : 0;
}

/// Solves with b 2^k and x0 2^k through `run(b_scaled, options_scaled)` and scales x, the
/// residual norms, ‖x‖ and the history back by 2^-k. Scaling by a power of two is exact, so the
/// iterates are those of the unscaled solve had its sums of squares not over- or underflowed.
/// The callback sees the unscaled iterate (a copy: this path is for extreme inputs only).
template <class Options, class Run>
void solve_rescaled(ConstVectorRef b, int k, const Options& opt, SolveResult& result, Run run) {
  const double up = std::ldexp(1.0, k), down = std::ldexp(1.0, -k);
  const Vector scaled_b = b * up;
  Options o = opt;
  if (o.x0.size() != 0) o.x0 *= up;
  if (opt.callback) {
    o.callback = [&opt, down](const IterationInfo& info) {
      const Vector x = info.x * down;
      return opt.callback(IterationInfo{info.iteration, info.rnorm * down, info.xnorm * down,
                                        info.anorm, info.acond, x});
    };
  }
  run(scaled_b, o);
  result.x *= down;
  SolveStats& st = result.stats;
  st.rnorm *= down;
  st.arnorm *= down;
  st.xnorm *= down;
  if (st.true_residual_norm > 0) st.true_residual_norm *= down;
  for (double& r : st.residual_history) r *= down;
}

/// The direct residual at exit: r = b − (A + dI) x into r (one application; r receives A x
/// first). Returns ‖r‖ (see norm_from_sum_of_squares); when it is not finite the caller ends the
/// solve (kOperatorNotFiniteAtExit).
template <LinearOperator Op>
double exit_residual(const Op& op, ConstVectorRef b, const Vector& x, double d, Vector& r,
                     KrylovSolve& solve) {
  solve.apply(op, x, r);
  return norm_from_sum_of_squares(shifted_residual(b, r, x, d, r), r);
}

}  // namespace detail
}  // namespace fisherkit::solvers
