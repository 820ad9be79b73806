#pragma once
// Linear conjugate gradients for SPD (A + d I) x = b, optionally preconditioned by an SPD M.
//
// Stopping: the recurred residual ‖r_k‖₂ ≤ rtol ‖b‖₂ (2-norm even with a preconditioner; relative
// to ‖b‖, also with a warm start) → Status::solved_rtol. CG never reports convergence on a matrix
// it cannot handle: pᵀ(A + dI)p ≤ 0 stops with Status::nonpositive_curvature (x is the last iterate
// before that direction), rᵀM⁻¹r ≤ 0 with r ≠ 0 (M not SPD) or a non-finite step length with
// Status::breakdown, NaN/Inf in b, x0 or an operator / preconditioner output with
// Status::non_finite. Warm start: x0 is used as the first iterate; if ‖b − (A + dI) x0‖ ≤ rtol ‖b‖,
// x0 is returned after 0 iterations (without x0 that is x = 0, for rtol ≥ 1, with its own message).
// b = 0 returns x = 0 after 0 iterations (Status::zero_rhs). A b of extreme magnitude (‖b‖ beyond
// 2^±256) is solved as b 2^k, exactly, so that rᵀr neither overflows nor underflows.
// With `verify_at_exit` (default) ‖b − (A + dI) x‖ is recomputed directly at the end (one operator
// application) into stats.true_residual_norm; the status is decided by the recurred residual.

#include "fisherkit/solvers/detail/vector_kernels.hpp"
#include "fisherkit/solvers/krylov_common.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

namespace fisherkit::solvers {

struct CgOptions {
  /// Solve (A + damping I) x = b; the shift is applied with each product. Must be ≥ 0.
  double damping = 0;
  /// Stop when the recurred ‖r‖₂ ≤ rtol ‖b‖₂.
  double rtol = 1e-10;
  /// Iteration cap; default 2 n (Eigen's default). Must be positive.
  std::optional<int> maxit;
  /// Optional SPD preconditioner applying M⁻¹ (empty: none, at no cost).
  Preconditioner preconditioner;
  /// Optional warm start (empty: x0 = 0). The tolerance stays relative to ‖b‖.
  Vector x0;
  /// Optional per-iteration callback; returning true stops with Status::user_stopped.
  IterationCallback callback;
  /// Record ‖r_k‖₂ for k = 0..iterations in stats.residual_history.
  bool record_history = false;
  /// Recompute ‖b − (A + dI) x‖ directly at exit (1 operator application).
  bool verify_at_exit = true;
};

/// Scratch vectors of one solve, reused across solves of the same size.
struct CgWorkspace {
  Vector r, p, q, z;

  void resize(Eigen::Index n, bool preconditioned) {
    r.resize(n);
    p.resize(n);
    q.resize(n);
    if (preconditioned) z.resize(n);
  }
};

/// In-place CG: writes into `result` (reusing its storage) with scratch from `ws`.
template <LinearOperator Op>
void cg(const Op& op, ConstVectorRef b, const CgOptions& opt, CgWorkspace& ws,
        SolveResult& result) {
  using Index = Eigen::Index;
  using detail::KrylovStop;
  detail::KrylovSolve solve(result);
  const Index n = op.size();
  detail::check_krylov_arguments("cg", n, b.size(), opt.x0, opt.damping, opt.rtol, opt.maxit);
  const double d = opt.damping;
  const int maxit = opt.maxit.value_or(static_cast<int>(std::min<Index>(2 * n, 1 << 30)));
  const bool precond = static_cast<bool>(opt.preconditioner);
  const bool warm = opt.x0.size() != 0;

  ws.resize(n, precond);
  const std::optional<double> b_norm =
      detail::begin_solve(b, opt.x0, opt.record_history, maxit, 200, result, solve);
  if (!b_norm) return;
  const double bnorm = *b_norm;
  // ρ = rᵀr over- or underflows for ‖b‖ beyond about 1e±77 within a solve: solve for b 2^k.
  if (const int k = detail::rescale_exponent(bnorm); k != 0)
    return detail::solve_rescaled(b, k, opt, result, [&](ConstVectorRef bs, const CgOptions& o) {
      cg(op, bs, o, ws, result);
    });
  Vector& x = result.x;
  SolveStats& st = result.stats;
  std::vector<double>& hist = st.residual_history;
  char msg[200];
  Status status = detail::status_of(KrylovStop::max_iterations);
  const char* text = detail::message_of(KrylovStop::max_iterations, 0, msg);

  // ---- r0 = b − (A + dI) x0 (x0 = 0 without a warm start) and the test before iterating ---------
  double rr = 0;
  if (warm) {
    const double r0norm = detail::warm_start_residual(op, b, opt.x0, d, x, ws.q, ws.r, solve);
    if (!std::isfinite(r0norm))
      return solve.finish(Status::non_finite, detail::kOperatorNotFiniteAtStart);
    rr = r0norm * r0norm;
  } else {
    x.setZero();
    ws.r = b;
    rr = bnorm * bnorm;
  }
  const double threshold = opt.rtol * bnorm;
  double rnorm = std::sqrt(rr);
  st.rnorm = rnorm;
  if (opt.record_history) hist.push_back(rnorm);
  if (detail::start_meets_rtol(rnorm, opt.rtol, bnorm, warm, result, solve)) return;

  double rho = rr;
  if (precond) {
    const auto start = detail::precondition_start(opt.preconditioner, ws.r, ws.z, solve);
    if (!start) return;
    rho = start->q;
    ws.p = ws.z;
  } else {
    ws.p = ws.r;
  }

  // ---- the iterations ---------------------------------------------------------------------------
  double* const xp = x.data();
  double* const rp = ws.r.data();
  double* const pp = ws.p.data();
  double* const qp = ws.q.data();
  int k = 0;
  bool stopped = false;
  while (!stopped) {
    ++k;
    solve.apply(op, ws.p, ws.q);
    const double pq = detail::fused_sum(n, [&](Index i) {
      const double t = qp[i] + d * pp[i];
      qp[i] = t;
      return pp[i] * t;
    });
    if (!std::isfinite(pq)) {
      status = detail::status_of(KrylovStop::operator_non_finite);
      text = detail::message_of(KrylovStop::operator_non_finite, k, msg);
      --k;
      break;
    }
    if (pq <= 0) {
      std::snprintf(msg, sizeof msg,
                    "nonpositive curvature p'(A + dI)p = %.3g at iteration %d: A + dI is not "
                    "positive definite",
                    pq, k);
      status = Status::nonpositive_curvature;
      text = msg;
      --k;
      break;
    }
    const double alpha = rho / pq;
    if (!std::isfinite(alpha)) {
      std::snprintf(msg, sizeof msg, "breakdown: the step length is not finite at iteration %d", k);
      status = Status::breakdown;
      text = msg;
      --k;
      break;
    }
    rr = detail::fused_sum(n, [&](Index i) {
      xp[i] += alpha * pp[i];
      const double t = rp[i] - alpha * qp[i];
      rp[i] = t;
      return t * t;
    });
    rnorm = std::sqrt(rr);
    if (opt.record_history) hist.push_back(rnorm);
    if (rnorm <= threshold) {
      status = Status::solved_rtol;
      text = "||r|| <= rtol ||b||: a solution to (A + dI) x = b found, given rtol";
      stopped = true;
    } else if (k >= maxit) {
      stopped = true;
    }
    if (opt.callback) {
      const IterationInfo info{k, rnorm, detail::norm_of(x), 0.0, 0.0, x};
      if (opt.callback(info) && !stopped) {
        status = detail::status_of(KrylovStop::user);
        text = detail::message_of(KrylovStop::user, k, msg);
        stopped = true;
      }
    }
    if (stopped) break;

    double rho_new = rr;
    const double* zp = rp;
    if (precond) {
      opt.preconditioner(ws.r, ws.z);
      rho_new = ws.r.dot(ws.z);
      zp = ws.z.data();
      if (!std::isfinite(rho_new)) {
        status = detail::status_of(KrylovStop::preconditioner_non_finite);
        text = detail::message_of(KrylovStop::preconditioner_non_finite, k, msg);
        break;
      }
      if (rho_new <= 0) {
        std::snprintf(msg, sizeof msg,
                      "breakdown: r'M^-1 r = %.3g <= 0 at iteration %d (preconditioner not "
                      "positive definite)",
                      rho_new, k);
        status = Status::breakdown;
        text = msg;
        break;
      }
    }
    const double beta = rho_new / rho;
    rho = rho_new;
    detail::fused_for(n, [&](Index i) { pp[i] = zp[i] + beta * pp[i]; });
  }

  // ---- statistics and the direct residual at exit -----------------------------------------------
  st.iterations = k;
  st.rnorm = rnorm;
  st.xnorm = detail::norm_of(x);
  if (opt.verify_at_exit && status != Status::non_finite) {
    const double tr = detail::exit_residual(op, b, x, d, ws.q, solve);
    if (!std::isfinite(tr))
      return solve.finish(Status::non_finite, detail::kOperatorNotFiniteAtExit);
    st.true_residual_norm = tr;
  }
  solve.finish(status, text);
}

/// CG with a caller-owned workspace (reused across solves).
template <LinearOperator Op>
SolveResult cg(const Op& op, ConstVectorRef b, const CgOptions& options, CgWorkspace& workspace) {
  SolveResult result;
  cg(op, b, options, workspace, result);
  return result;
}

/// CG for (A + options.damping I) x = b.
template <LinearOperator Op>
SolveResult cg(const Op& op, ConstVectorRef b, const CgOptions& options = {}) {
  CgWorkspace workspace;
  return cg(op, b, options, workspace);
}

}  // namespace fisherkit::solvers
