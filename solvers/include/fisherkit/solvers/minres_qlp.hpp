#pragma once
// MINRES-QLP (Choi, Paige & Saunders, SISC 33(4) 2011; Choi & Saunders, TOMS Alg. 937) for
// symmetric (A + d I) x = b, indefinite or singular included. It follows the SOL reference codes:
// MINRES iterations while the condition estimate stays below `trancond`, then QLP iterations,
// whose last two solution components stay revisable so that a tiny diagonal of L (a numerically
// singular T_k) is dropped and x is the minimum-length (pseudoinverse) solution, for consistent and
// inconsistent singular systems alike. Flags and their priorities are those of minresQLP.m.
//
// Stopping (all estimates are recurred, O(1) per iteration):
//   relres  = ‖r_k‖ / (‖A‖ ‖x_k‖ + ‖b‖) ≤ rtol           → solved_rtol        (flag 1)
//   relAres = ‖A r_{k−1}‖ / (‖A‖ ‖r_{k−1}‖) ≤ rtol        → least_squares_rtol (flag 2)
//     and |ψ_k| ≤ rtol φ_k (see the minimum-length choice below)
//   the same with rtol = eps                              → solved_eps / least_squares_eps (3, 4)
//   ‖A‖ ‖x‖ eps ≥ ‖b‖ (x is an eigenvector)                → eigenvector        (flag 5)
//   ‖x‖ ≥ maxxnorm, Acond ≥ acondlim, k = maxit            → xnorm_limit, acond_limit,
//                                                            max_iterations (both limits are off
//                                                            by default)
//   T_k numerically singular: |γ_k| ≤ 10 √n eps ‖A‖, or the end of the Krylov space (β_{k+1} ≤
//   √eps ‖A‖) with |γ_k| ≤ 2 β_{k+1}                       → singular           (flag 9)
//   looks LS, |γ_k| ≤ √eps ‖A‖ and relAres rising (attainable accuracy reached)  → singular
// where ‖A‖, ‖x‖ and Acond are the method's estimates and, with a preconditioner M, norms of r are
// M⁻¹-norms. On the LS, Acond and (LS-like) xnorm exits the reference "backs up": the iteration
// count and the rnorm / Acond estimates are those of the previous iterate. With `verify_at_exit`
// (default) r = b − (A + dI) x and (A + dI) r are computed directly at the end (two operator
// applications, as the SOL codes do); when the loop ended on acond_limit, singular,
// max_iterations or an exhausted Lanczos process (β_{k+1} ≤ eps ‖A‖) and these direct residuals
// pass the relres test, the relAres test, or ‖(A + dI) r‖ ≤ 10 √n eps ‖A‖ (‖A‖ ‖x‖ + ‖b‖) (the
// normal equations hold to rounding: attainable where relAres ≤ rtol is not, when ‖r‖ is small),
// the status says so (solved_rtol, least_squares_rtol, least_squares_eps).
//
// The minimum-length choice (singular systems). In QLP form x_k = W_k u with orthonormal W_k, and
// only the last components of u are still open; whatever null-space content the iterate has is
// carried by the last one, u_k = ψ_k / γ_k, where ψ_k is the component of the rotated residual
// that u_k cancels (without u_k the residual is ‖(ψ_k, φ_k)‖ instead of φ_k). Each iteration
// leaves u_k out of x_k — x_k = x_{k−2} + u_{k−1} w_{k−1}, the minimum-length candidate — when
// T_k is numerically singular (the flag-9 tests above: u_k would be a step of order 1/γ_k along a
// null vector of A), or when u_k buys no residual along a near-null direction: |γ_k| ≤ √eps ‖A‖
// and |ψ_k| ≤ φ_k. Later iterations recompute that component as u_{k−1}, so nothing is lost; a
// dropped step forces the QLP form from then on. The least-squares exits need u_k left out and
// |ψ_k| ≤ rtol φ_k, so x is the minimum-length candidate and its residual that of the full
// iterate to rtol; an LS test met by the full iterate alone (possible while its null-space
// content is still large) does not stop the solve. A least-squares status from the direct check
// at exit requires that x is the minimum-length candidate, or that the last direction is not
// near-null. (The reference keeps u_k on every exit but flag 9, and on an exhausted Krylov space
// a |γ_k| just above eps ‖A‖ — γ_k is then no smaller than β_{k+1} — made it step ~1e15 along
// the null vector; Krylov.jl likewise leaves τ_k w_k out on its inconsistent exits.)
//
// Inconsistent singular systems and a tight rtol. Once the Ritz value of T_k nearest the null
// space has converged (|γ_k| ≲ 1e-8 ‖A‖), rounding amplified by 1/|γ_k| makes the lagged relAres
// grow again, so for rtol below the attainable value (≈ 5e-9 on a 40 × 40 test with 5 null
// eigenvalues) the LS test cannot fire. The loop then stops at the turn of relAres when the system
// looks like least squares and |γ_k| ≤ √eps ‖A‖: the status is Status::singular — rtol was not
// met — with x the minimum-length candidate to the attainable accuracy (a few 1e-8 off pinv(A) b
// in the tests), upgraded by the direct check at exit when it passes.
//
// Warm start: with x0 the solver iterates on the correction system (A + dI) Δ = b − (A + dI) x0 and
// returns x = x0 + Δ. The tolerance stays relative to ‖b‖ (not to ‖b − (A + dI) x0‖): relres uses
// ‖A‖ ‖Δ‖ + ‖b‖ in its denominator, and if ‖b − (A + dI) x0‖ ≤ rtol ‖b‖ already, x0 is returned
// after 0 iterations. b = 0 returns x = 0 (even with x0) after 0 iterations. On a singular system
// x0's null-space part stays in x (Δ is the minimum-length correction), so x is the
// minimum-length solution only when x0 has none. Likewise with a preconditioner M = CCᵀ the
// length minimised is that of the preconditioned unknown.

#include "fisherkit/solvers/detail/vector_kernels.hpp"
#include "fisherkit/solvers/krylov_common.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace fisherkit::solvers {

struct MinresQlpOptions {
  /// Solve (A + damping I) x = b; the shift is applied inside the Lanczos step. Must be ≥ 0.
  double damping = 0;
  /// Tolerance of the relres and relAres tests (see the header comment). The SOL codes default to
  /// eps; 1e-10 suits an inner natural-gradient solve.
  double rtol = 1e-10;
  /// Iteration cap; default 4 n (the SOL default). Must be positive.
  std::optional<int> maxit;
  /// Stop when the ‖x‖ estimate reaches this bound. Off by default (+∞; the SOL codes use 1e7):
  /// the solution of a well-posed system can be that long, and on singular systems the iterate
  /// never takes the long step along a null vector that the bound used to catch.
  double maxxnorm = std::numeric_limits<double>::infinity();
  /// Stop when the condition estimate reaches this bound. Off by default (+∞; the SOL codes use
  /// 1e15): on a singular system the estimate grows without bound while x converges to the
  /// minimum-length solution.
  double acondlim = std::numeric_limits<double>::infinity();
  /// Switch from MINRES to QLP iterations once Acond ≥ trancond (SOL default 1e7). 1: QLP from the
  /// start; ≥ acondlim: pure MINRES (slightly cheaper per iteration).
  double trancond = 1e7;
  /// Optional SPD preconditioner applying M⁻¹ (empty: none, at no cost).
  Preconditioner preconditioner;
  /// Optional warm start (empty: x0 = 0). The tolerance stays relative to ‖b‖.
  Vector x0;
  /// Optional per-iteration callback; returning true stops with Status::user_stopped.
  IterationCallback callback;
  /// Record the residual estimates ‖r_k‖ for k = 0..iterations in stats.residual_history.
  bool record_history = false;
  /// Recompute r and (A + dI) r directly at exit (2 operator applications; see the header).
  bool verify_at_exit = true;
};

/// Scratch vectors of one solve, reused across solves of the same size so a training loop
/// allocates nothing after the first call. Contents between calls are meaningless.
struct MinresQlpWorkspace {
  Vector v, r1, r2, y, z, w, wl, wl2;

  void resize(Eigen::Index n, bool preconditioned) {
    for (Vector* p : {&v, &r1, &r2, &y, &w, &wl, &wl2}) p->resize(n);
    if (preconditioned) z.resize(n);
  }
};

namespace detail {

enum class QlpStop {
  running,
  beta2_zero_eigenvector,  // flag −1
  ab_zero,                 // flag 0 with b ≠ 0: (A + dI) b = 0
  solved_rtol,             // 1
  ls_rtol,                 // 2
  solved_eps,              // 3
  ls_eps,                  // 4
  eigenvector,             // 5
  xnorm,                   // 6
  acond,                   // 7
  maxit,                   // 8
  singular,                // 9
  ls_stalled,              // 9 on a least-squares problem: relAres turned upward, T_k near singular
  lanczos_end,             // F90 istop 1: β_{k+1} ≤ eps ‖A‖, the Krylov space is invariant
  operator_non_finite,
  preconditioner_non_finite,
  preconditioner_indefinite,
  user,
};

// The scalar state of one solve, named as in SOL's minresQLP.m (its variable in parentheses where
// the spelling differs). Iteration k builds column k of the Lanczos tridiagonal T_k (β_k, α_k,
// β_{k+1}), reduces it by the left reflections Q_k to upper-tridiagonal R_k (QR), turns R_k into
// lower-tridiagonal L_k by the right reflections P_k (R_k = L_k P_k, the "LQ" of "QLP"), and solves
// L_k u = t_k, t_k = τ-vector, by forward substitution for its last three components.
struct QlpState {
  QlpState(double beta1, double rhs_norm_)
      : rhs_norm(rhs_norm_),
        betan(beta1),
        phi(beta1),
        rnorm(beta1),
        relres(rnorm / rhs_norm_),
        rnorml(rnorm) {}

  double rhs_norm;  // ‖b‖ in the norm of the residuals (M⁻¹-norm with a preconditioner)
  double gamma_floor = 0;  // |γ_k| / ‖A‖ at or below which T_k is numerically singular
  int itn = 0;             // k
  int qlpiter = 0;         // QLP iterations so far (the switch from MINRES is one-way)

  // Lanczos: β_{k−1} (betal), β_k (beta), β_{k+1} (betan), α_k (alfa); ‖(β_k, α_k, β_{k+1})‖.
  double beta = 0, betan, betal = 0, alfa = 0, pnorm = 0;
  // Left reflection Q_k = [c_k s_k; s_k −c_k] (cs, sn), the entries of R_k it makes:
  // δ_k (dlta, also dlta_QLP before the right reflections), γ̄_k (gbar), ε_k (epln), and for the
  // next column δ̄_{k+1} (dltan), ε_{k+1} (eplnn); γ_k, γ_{k−1}, γ_{k−2} (gama, gamal, gamal2;
  // gama_tmp is γ_k before P_{k−2,k}); the right-hand side τ_k, τ_{k−1}, τ_{k−2} and φ_k = ‖r_k‖.
  double cs = -1, sn = 0;
  double dltan = 0, eplnn = 0, epln = 0, dlta = 0, dlta_qlp = 0, gbar = 0;
  double gama = 0, gamal = 0, gamal2 = 0, gama_tmp = 0;
  double tau = 0, taul = 0, taul2 = 0, phi;
  // Right reflections P_{k−2,k} (cr1, sr1 after P_{k−1,k+1} becomes it) and P_{k−1,k} (cr2,
  // sr2), and the sub-diagonals of L_k they make: η_k, ϑ_k (eta, vepln) and their lags.
  double cr1 = -1, sr1 = 0, cr2 = -1, sr2 = 0;
  double eta = 0, etal = 0, etal2 = 0, vepln = 0, veplnl = 0, veplnl2 = 0;
  // The last components of u (L_k u = t): u_k, u_{k−1}, …, u_{k−4}.
  double u = 0, ul = 0, ul2 = 0, ul3 = 0, ul4 = 0;
  // ψ_k = γ_k u_k (the residual component u_k cancels) and whether u_k is left out of x_k.
  double psi = 0;
  bool dropped = false;
  // Norm estimates: ‖x_k‖, ‖x_{k−2}‖ (xl2norm), ‖A‖, cond(A), min |diag(L)| (gmin, gminl).
  double xnorm = 0, xl2norm = 0, anorm = 0, acond = 1, gmin = 0, gminl = 0;
  double rnorm, relres, relresl = 0, relAresl = 0;
  // What a switch from MINRES to QLP directions at the next step needs (minresQLP.m's *_QLP).
  double gamal_qlp = 0, vepln_qlp = 0, gama_qlp = 0, ul_qlp = 0, u_qlp = 0;
  // The previous iterate's estimates, reported when the solver backs up.
  double acondl = 1, rnorml, arnorml = 0;
  bool likels = false, backed_up = false, x_not_updated = false;
};

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// The Lanczos step (minresQLP.m "Lanczos"): y = (A + dI) v_k − (β_k/β_{k−1}) r1 − (α_k/β_k) r2
/// in two fused passes, α_k = v_kᵀ(A + dI) v_k, then r1 ← r2, r2 ← y and β_{k+1} = ‖r2‖ (with a
/// preconditioner √(r2ᵀ M⁻¹ r2), z = M⁻¹ r2). Returns running, or the failure that stopped it
/// (β_{k+1} is then left as it was).
template <LinearOperator Op>
QlpStop lanczos_step(const Op& op, double d, const Preconditioner& minv, MinresQlpWorkspace& ws,
                     QlpState& s, KrylovSolve& solve) {
  using Index = Eigen::Index;
  const Index n = ws.v.size();
  s.betal = s.beta;
  s.beta = s.betan;
  solve.apply(op, ws.v, ws.y);
  const double c1 = s.itn >= 2 ? s.beta / s.betal : 0.0;
  const double* vp = ws.v.data();
  const double* r1p = ws.r1.data();
  double* yp = ws.y.data();
  s.alfa = fused_sum(n, [&](Index i) {
    const double t = yp[i] + d * vp[i] - c1 * r1p[i];
    yp[i] = t;
    return vp[i] * t;
  });
  if (!std::isfinite(s.alfa)) return QlpStop::operator_non_finite;
  const double c2 = s.alfa / s.beta;
  const double* r2p = ws.r2.data();
  const double yy = fused_sum(n, [&](Index i) {
    const double t = yp[i] - c2 * r2p[i];
    yp[i] = t;
    return t * t;
  });
  ws.r1.swap(ws.r2);  // r1 ← r2, r2 ← y, y ← free
  ws.r2.swap(ws.y);
  // β from a sum of squares overflows for ‖A‖ beyond about 1e154 and underflows to a false
  // β = 0 (b "an eigenvector") below about 1e-154: both fall back to a scaled norm.
  const double rnorm2 = norm_from_sum_of_squares(yy, ws.r2);
  if (!std::isfinite(rnorm2)) return QlpStop::operator_non_finite;
  if (minv) {
    minv(ws.r2, ws.z);
    const double bsq = ws.r2.dot(ws.z);
    if (exact_sum_of_squares(bsq)) {
      s.betan = std::sqrt(bsq);
    } else {
      if (!ws.z.allFinite()) return QlpStop::preconditioner_non_finite;
      const double beta = sqrt_dot_scaled(ws.r2, ws.z);
      if (std::isnan(beta)) return QlpStop::preconditioner_indefinite;
      s.betan = beta;
    }
  } else {
    s.betan = rnorm2;
  }
  return QlpStop::running;
}

/// β₂ = 0 at the first step without a preconditioner: b is an eigenvector of A + dI (r1 holds the
/// initial residual), so x = x + r1 / α₁ exactly (flag −1), or (A + dI) b = 0 and x = 0 is the
/// minimum-length least-squares solution (flag 0).
inline QlpStop first_step_eigenvector(const MinresQlpWorkspace& ws, Vector& x, QlpState& s,
                                      double beta1) {
  QlpStop flag;
  if (s.alfa == 0) {
    flag = QlpStop::ab_zero;
    s.rnorm = beta1;
  } else {
    x += ws.r1 / s.alfa;
    flag = QlpStop::beta2_zero_eigenvector;
    s.rnorm = 0;
  }
  s.anorm = std::abs(s.alfa);
  s.xnorm = detail::norm_of(x);
  return flag;
}

/// The previous left reflection Q_{k−1} on column k of T_k, then the new one Q_k, which zeroes
/// β_{k+1} (minresQLP.m "Previous left reflection" and "Current left reflection"): δ_k, γ̄_k,
/// ε_{k+1}, δ̄_{k+1}, γ_k = ‖(γ̄_k, β_{k+1})‖; τ_k = c_k φ_{k−1}, φ_k = s_k φ_{k−1}.
inline void left_reflections(QlpState& s) {
  s.pnorm = s.itn == 1 ? std::hypot(s.alfa, s.betan) : norm3(s.beta, s.alfa, s.betan);
  const double dbar = s.dltan;
  s.dlta = s.cs * dbar + s.sn * s.alfa;
  s.epln = s.eplnn;
  s.gbar = s.sn * dbar - s.cs * s.alfa;
  s.eplnn = s.sn * s.betan;
  s.dltan = -s.cs * s.betan;
  s.dlta_qlp = s.dlta;
  s.gamal2 = s.gamal;
  s.gamal = s.gama;
  sym_ortho(s.gbar, s.betan, s.cs, s.sn, s.gama);
  s.gama_tmp = s.gama;
  s.taul2 = s.taul;
  s.taul = s.tau;
  s.tau = s.cs * s.phi;
  s.phi = s.sn * s.phi;
}

/// The previous right reflection P_{k−2,k}, then the current one P_{k−1,k} (minresQLP.m "Previous
/// right reflection" and "Current right reflection"): the new row of L_k, (η_k, ϑ_k, γ_k), and
/// γ_{k−1} final.
inline void right_reflections(QlpState& s) {
  if (s.itn > 2) {
    s.veplnl2 = s.veplnl;
    s.etal2 = s.etal;
    s.etal = s.eta;
    const double dlta_tmp = s.sr2 * s.vepln - s.cr2 * s.dlta;
    s.veplnl = s.cr2 * s.vepln + s.sr2 * s.dlta;
    s.dlta = dlta_tmp;
    s.eta = s.sr2 * s.gama;
    s.gama = -s.cr2 * s.gama;
  }
  if (s.itn > 1) {
    double r = 0;
    sym_ortho(s.gamal, s.dlta, s.cr1, s.sr1, r);
    s.gamal = r;
    s.vepln = s.sr1 * s.gama;
    s.gama = -s.cr1 * s.gama;
  }
}

/// Forward substitution L_k u = t for u_{k−2} and u_{k−1} (final) and u_k (minresQLP.m "Update
/// xnorm"), then the choice of the iterate: u_k is dropped (x_k = x_{k−2} + u_{k−1} w_{k−1}, the
/// minimum-length candidate) when T_k is numerically singular, when ‖x‖ would pass maxxnorm on a
/// least-squares-like problem (flag 6), when relAres turned upward on a least-squares problem
/// (see the header), or when u_k buys no residual along a near-null direction (see below). Then
/// ‖x_{k−2}‖ and ‖x_k‖. Returns the flag of a stop decided here (singular, xnorm, ls_stalled) or
/// running.
inline QlpStop solve_last_components(QlpState& s, double maxxnorm) {
  QlpStop flag = QlpStop::running;
  s.ul4 = s.ul3;
  s.ul3 = s.ul2;
  if (s.itn > 2) s.ul2 = (s.taul2 - s.etal2 * s.ul4 - s.veplnl2 * s.ul3) / s.gamal2;
  if (s.itn > 1) s.ul = (s.taul - s.etal * s.ul3 - s.veplnl * s.ul2) / s.gamal;
  const double xnorm_tmp = norm3(s.xl2norm, s.ul2, s.ul);
  // "Looks like least squares": the lagged ‖A r‖ test is ahead of the residual test. The
  // residual is measured against ‖b‖ alone (the reference divides by ‖A‖ ‖x‖ + ‖b‖ too, which
  // shrinks exactly when a near-null component makes x explode, hiding the LS character).
  s.likels = s.relAresl < s.rnorm / s.rhs_norm;
  // A diagonal of L at rounding level relative to ‖A‖ means T_k is numerically singular: drop
  // the component and stop (the reference's |γ_k| ≤ eps test, scale-invariant and with the
  // rounding of the Lanczos process in it: 10 √n eps ‖A‖; a u_k computed across such a γ_k is
  // at least 1e-3 wrong relative to ‖b‖ / ‖A‖).
  const double gama_floor = s.gamma_floor * std::max(s.anorm, s.pnorm);
  const double anorm_now = std::max({s.anorm, s.pnorm, std::abs(s.gama)});
  const double abs_gama = std::abs(s.gama);
  // ψ_k = γ_k u_k, the k-th component of Q_k(β₁e₁ − T_{k+1,k} y) that u_k cancels: without u_k
  // the residual is ‖(ψ_k, φ_k)‖ instead of φ_k (both exact in exact arithmetic).
  s.psi = s.tau - s.eta * s.ul2 - s.vepln * s.ul;
  // The end of the Krylov space on a singular T_k (Lanczos breakdown, F90 istop 1, with T_k
  // singular to within it): β_{k+1} is tiny and γ_k, whose square is γ̄_k² + β_{k+1}² before the
  // right reflections, is no larger than β_{k+1} allows — γ̄_k ≈ 0. u_k = ψ_k / γ_k would then be
  // a step of size ~1/β_{k+1} along a null vector of A; drop it (the reference's flag 9 at the
  // breakdown's own rounding level instead of eps ‖A‖).
  const bool ended_singular = s.betan <= std::sqrt(kEps) * anorm_now && abs_gama <= 2 * s.betan;
  // On a least-squares problem the lagged relAres (its value for this step is known already)
  // falls until T_k's near-null Ritz value has converged; from then on rounding, amplified by
  // 1/|γ_k|, makes it grow each step (see the header). Stop at the turn.
  const double ls_turn_gamma = std::sqrt(kEps);
  const bool ls_turned = s.likels && s.itn > 2 &&
                         std::hypot(s.gbar, s.dltan) / anorm_now > s.relAresl &&
                         abs_gama <= ls_turn_gamma * anorm_now;
  s.dropped = true;
  if (ls_turned) {
    s.u = 0;
    flag = QlpStop::ls_stalled;
  } else if (ended_singular) {
    s.u = 0;
    flag = QlpStop::singular;
  } else if (abs_gama > gama_floor && xnorm_tmp < maxxnorm) {
    s.u = s.psi / s.gama;
    if (std::hypot(xnorm_tmp, s.u) > maxxnorm && s.likels) {
      s.u = 0;
      flag = QlpStop::xnorm;
    } else {
      // The minimum-length choice: along a near-null direction of T_k (|γ_k| ≤ √eps ‖A‖, where
      // u_k would be a long step along a Ritz vector of a zero eigenvalue) a component that
      // removes no more of the residual than φ_k (|ψ_k| ≤ φ_k) only lengthens x: leave it out
      // of this iterate. Later iterations recompute it as u_{k−1}.
      s.dropped = abs_gama <= ls_turn_gamma * anorm_now && std::abs(s.psi) <= s.phi;
      if (s.dropped) s.u = 0;
    }
  } else {
    s.u = 0;
    flag = QlpStop::singular;
  }
  s.xl2norm = std::hypot(s.xl2norm, s.ul2);
  s.xnorm = norm3(s.xl2norm, s.ul, s.u);
  return flag;
}

/// The MINRES update (minresQLP.m "MINRES updates"): w_k = (v_k − ε_k w_{k−2} − δ_k w_{k−1}) / γ_k
/// and x_k = x_{k−1} + τ_k w_k, with v_{k+1} = src / β_{k+1} formed in the same pass. When ‖x‖
/// would pass maxxnorm the step is not taken (x stays x_{k−1}, flag 6).
inline void minres_update(MinresQlpWorkspace& ws, Vector& x, const double* src, double inv_betan,
                          double maxxnorm, QlpState& s, QlpStop& flag) {
  const double scale = s.gama_tmp > 0 ? 1.0 / s.gama_tmp : 0.0;
  double step = s.tau;
  if (!(s.xnorm < maxxnorm)) {
    step = 0;  // x would grow past maxxnorm: keep x_{k−1}
    flag = QlpStop::xnorm;
    s.x_not_updated = true;
  }
  double* xp = x.data();
  double* vp = ws.v.data();
  const double* wlp = ws.wl.data();  // w_{k−2}
  const double* wp = ws.w.data();    // w_{k−1}
  double* wl2p = ws.wl2.data();      // w_{k−3}, no longer needed: receives w_k
  const double e = s.epln, dq = s.dlta_qlp;
  fused_for(x.size(), [&](Eigen::Index i) {
    const double wn = (vp[i] - e * wlp[i] - dq * wp[i]) * scale;
    wl2p[i] = wn;
    xp[i] += step * wn;
    vp[i] = src[i] * inv_betan;
  });
  ws.wl2.swap(ws.wl);  // (wl2, wl, w) ← (w_{k−2}, w_{k−1}, w_k)
  ws.wl.swap(ws.w);
}

/// On the first QLP iteration, turns the MINRES directions into QLP ones with the quantities saved
/// at the previous step (minresQLP.m "MINRES-QLP updates", QLPiter == 1): w_{k−2} = γ_{k−2} w_{k−2}
/// + ϑ_{k−1} w_{k−1} (k > 2), w_{k−1} = γ_{k−1} w_{k−1}, and x_{k−2} = x_{k−1} − u_{k−2} w_{k−2}
/// − u_{k−1} w_{k−1} into wl2's storage, which holds x_{k−2} from then on.
inline void switch_to_qlp_directions(MinresQlpWorkspace& ws, const Vector& x, const QlpState& s) {
  if (s.itn > 1) {
    const double a = s.gamal_qlp, bq = s.vepln_qlp, g = s.gama_qlp, c1 = s.ul_qlp, c0 = s.u_qlp;
    const bool rebuild_wl = s.itn > 2;
    const double* xp = x.data();
    double* wp = ws.w.data();
    double* wlp = ws.wl.data();
    double* xl2p = ws.wl2.data();
    fused_for(x.size(), [&](Eigen::Index i) {
      const double wli = rebuild_wl ? a * wlp[i] + bq * wp[i] : wlp[i];
      const double wi = g * wp[i];
      wlp[i] = wli;
      wp[i] = wi;
      xl2p[i] = xp[i] - c1 * wli - c0 * wi;
    });
  } else {
    ws.wl2.setZero();
  }
}

/// The QLP update (minresQLP.m "MINRES-QLP updates"): P_{k−2,k} and P_{k−1,k} applied to
/// (w_{k−2}, w_{k−1}, v_k) give the new (w_{k−2}, w_{k−1}, w_k); x_{k−2} += u_{k−2} w_{k−2} is
/// final and x_k = x_{k−2} + u_{k−1} w_{k−1} + u_k w_k; v_{k+1} = src / β_{k+1} in the same pass.
inline void qlp_update(MinresQlpWorkspace& ws, Vector& x, const double* src, double inv_betan,
                       const QlpState& s) {
  using Index = Eigen::Index;
  const Index n = x.size();
  double* xp = x.data();
  double* vp = ws.v.data();
  double* wp = ws.w.data();
  double* wlp = ws.wl.data();
  double* xl2p = ws.wl2.data();
  const double c_1 = s.cr1, s_1 = s.sr1, c_2 = s.cr2, s_2 = s.sr2, a2 = s.ul2, a1 = s.ul, a0 = s.u;
  if (s.itn == 1) {
    fused_for(n, [&](Index i) {
      const double w2n = wlp[i];
      const double w1n = s_1 * vp[i];
      const double w0n = -c_1 * vp[i];
      wlp[i] = w1n;
      wp[i] = w0n;
      xl2p[i] += a2 * w2n;
      xp[i] = xl2p[i] + a1 * w1n + a0 * w0n;
      vp[i] = src[i] * inv_betan;
    });
  } else if (s.itn == 2) {
    fused_for(n, [&](Index i) {
      const double w2n = wlp[i];
      const double w1n = c_1 * wp[i] + s_1 * vp[i];
      const double w0n = s_1 * wp[i] - c_1 * vp[i];
      wlp[i] = w1n;
      wp[i] = w0n;
      xl2p[i] += a2 * w2n;
      xp[i] = xl2p[i] + a1 * w1n + a0 * w0n;
      vp[i] = src[i] * inv_betan;
    });
  } else {
    fused_for(n, [&](Index i) {
      const double w2n = c_2 * wlp[i] + s_2 * vp[i];
      const double t = s_2 * wlp[i] - c_2 * vp[i];
      const double w1n = c_1 * wp[i] + s_1 * t;
      const double w0n = s_1 * wp[i] - c_1 * t;
      wlp[i] = w1n;
      wp[i] = w0n;
      xl2p[i] += a2 * w2n;
      xp[i] = xl2p[i] + a1 * w1n + a0 * w0n;
      vp[i] = src[i] * inv_betan;
    });
  }
}

/// The next right reflection P_{k−1,k+1} (on γ_{k−1} and ε_{k+1}), and what a later switch to QLP
/// directions needs (minresQLP.m "Compute the next right reflection" and the *_QLP saves).
inline void next_right_reflection(QlpState& s) {
  const double gamal_tmp = s.gamal;
  sym_ortho(gamal_tmp, s.eplnn, s.cr2, s.sr2, s.gamal);
  s.gamal_qlp = gamal_tmp;
  s.vepln_qlp = s.vepln;
  s.gama_qlp = s.gama;
  s.ul_qlp = s.ul;
  s.u_qlp = s.u;
}

/// Norm estimates (minresQLP.m "Estimate various norms"): ‖A‖ the largest of the ‖T_k column‖ and
/// |γ| seen, min |γ| over diag(L_k) and Acond = ‖A‖ / min |γ|; ‖r_k‖ = φ_k (kept when T_k is
/// singular), relres_k = ‖r_k‖ / (‖A‖ ‖x_k‖ + ‖b‖), the lagged ‖A r_{k−1}‖ = ‖r_{k−1}‖ ‖(γ̄_k,
/// δ̄_{k+1})‖ and relAres_{k−1} = ‖(γ̄_k, δ̄_{k+1})‖ / ‖A‖.
inline void estimate_norms(QlpState& s) {
  const double abs_gama = std::abs(s.gama);
  s.anorm = std::max({s.anorm, s.pnorm, s.gamal, abs_gama});
  if (s.itn == 1) {
    s.gmin = s.gama;
    s.gminl = s.gmin;
  } else {
    const double gminl2 = s.gminl;
    s.gminl = s.gmin;
    s.gmin = std::min({gminl2, s.gamal, abs_gama});
  }
  s.acondl = s.acond;
  s.acond = s.gmin > 0 ? s.anorm / s.gmin : std::numeric_limits<double>::infinity();
  s.rnorml = s.rnorm;
  s.relresl = s.relres;
  s.rnorm = s.dropped ? std::hypot(s.phi, s.psi) : s.phi;
  s.relres = s.rnorm / (s.anorm * s.xnorm + s.rhs_norm);
  const double rootl = std::hypot(s.gbar, s.dltan);
  s.arnorml = s.rnorml * rootl;
  s.relAresl = s.anorm > 0 ? rootl / s.anorm : 0.0;
}

/// The stopping tests (minresQLP.m "See if any of the stopping criteria are satisfied"), lowest
/// priority first so that later ones override; only a running or singular iteration is tested.
inline QlpStop stopping_tests(const QlpState& s, QlpStop flag, int maxit, double rtol, double beta1,
                              const MinresQlpOptions& opt) {
  if (flag == QlpStop::running || flag == QlpStop::singular) {
    if (s.betan <= kEps * s.anorm) flag = QlpStop::lanczos_end;
    if (s.itn >= maxit) flag = QlpStop::maxit;
    if (s.acond >= opt.acondlim) flag = QlpStop::acond;
    if (s.xnorm >= opt.maxxnorm) flag = QlpStop::xnorm;
    if (s.anorm * s.xnorm * kEps >= beta1) flag = QlpStop::eigenvector;
    if (1 + s.relAresl <= 1 && s.dropped && std::abs(s.psi) <= kEps * s.phi) flag = QlpStop::ls_eps;
    if (1 + s.relres <= 1) flag = QlpStop::solved_eps;
    if (s.relAresl <= rtol && s.dropped && std::abs(s.psi) <= std::max(rtol, kEps) * s.phi)
      flag = QlpStop::ls_rtol;
    if (s.relres <= rtol) flag = QlpStop::solved_rtol;
  }
  return flag;
}

/// Backing up (minresQLP.m): the LS, Acond, stalled-LS and (LS-like or x not updated) xnorm exits
/// judge the previous iterate, so its Acond, ‖r‖ and relres are reported. Returns whether it did.
inline bool back_up(QlpState& s, QlpStop flag) {
  if (flag == QlpStop::ls_rtol || flag == QlpStop::ls_eps || flag == QlpStop::acond ||
      flag == QlpStop::ls_stalled || (flag == QlpStop::xnorm && (s.likels || s.x_not_updated))) {
    s.backed_up = true;
    s.acond = s.acondl;
    s.rnorm = s.rnorml;
    s.relres = s.relresl;
    return true;
  }
  return false;
}

/// The status and message of the stop the loop ended on (not for the input failures).
inline std::pair<Status, const char*> qlp_status(QlpStop flag, bool verify_at_exit) {
  char unused[1];
  switch (flag) {
    case QlpStop::beta2_zero_eigenvector:
      return {Status::eigenvector, "beta2 = 0: b is an eigenvector of A + dI and x = b / alpha1"};
    case QlpStop::ab_zero:
      return {Status::least_squares_eps,
              "(A + dI) b = 0: x = 0 is the minimum-length least-squares solution"};
    case QlpStop::solved_rtol:
      return {Status::solved_rtol, "a solution to (A + dI) x = b found, given rtol"};
    case QlpStop::solved_eps:
      return {Status::solved_eps, "a solution to (A + dI) x = b found, given eps"};
    case QlpStop::ls_rtol:
      return {Status::least_squares_rtol,
              "minimum-length solution of the singular least-squares problem, given rtol"};
    case QlpStop::ls_eps:
      return {Status::least_squares_eps,
              "minimum-length solution of the singular least-squares problem, given eps"};
    case QlpStop::eigenvector:
      return {Status::eigenvector, "x has converged to an eigenvector of A + dI"};
    case QlpStop::xnorm: return {Status::xnorm_limit, "the estimate of ||x|| reached maxxnorm"};
    case QlpStop::acond:
      return {Status::acond_limit, "the condition estimate Acond reached acondlim"};
    case QlpStop::maxit:
      return {status_of(KrylovStop::max_iterations),
              message_of(KrylovStop::max_iterations, 0, unused)};
    case QlpStop::singular:
      return {Status::singular,
              "the system appears exactly singular (|gamma_k| at rounding level or below "
              "beta_{k+1} at the end of the Krylov space)"};
    case QlpStop::ls_stalled:
      return {Status::singular,
              "singular LS problem: relAres stalled above rtol; x is min-length to attainable "
              "accuracy"};
    case QlpStop::lanczos_end:
      if (verify_at_exit)
        return {Status::breakdown,
                "the Lanczos process ended (beta_{k+1} <= eps ||A||) without an acceptable "
                "solution"};
      return {Status::least_squares_eps,
              "the Lanczos process ended (beta_{k+1} <= eps ||A||): x is the minimum-length "
              "least-squares solution on an invariant Krylov subspace"};
    case QlpStop::user:
      return {status_of(KrylovStop::user), message_of(KrylovStop::user, 0, unused)};
    default: break;
  }
  return {Status::max_iterations, ""};
}

/// The exits on which the direct residuals at exit may show that rtol was met after all.
inline bool upgradable(QlpStop flag) {
  return flag == QlpStop::acond || flag == QlpStop::singular || flag == QlpStop::ls_stalled ||
         flag == QlpStop::maxit || flag == QlpStop::lanczos_end;
}

}  // namespace detail

/// In-place MINRES-QLP: writes into `result` (reusing its storage) with scratch from `ws`.
template <LinearOperator Op>
void minres_qlp(const Op& op, ConstVectorRef b, const MinresQlpOptions& opt, MinresQlpWorkspace& ws,
                SolveResult& result) {
  using detail::QlpStop;
  using Index = Eigen::Index;
  detail::KrylovSolve solve(result);
  const Index n = op.size();
  detail::check_krylov_arguments("minres_qlp", n, b.size(), opt.x0, opt.damping, opt.rtol,
                                 opt.maxit);
  if (!(opt.maxxnorm > 0) || !(opt.acondlim > 0) || !(opt.trancond >= 0))
    throw std::invalid_argument("minres_qlp: maxxnorm and acondlim must be > 0, trancond >= 0");

  const double d = opt.damping;
  const double rtol = opt.rtol;
  const int maxit = opt.maxit.value_or(static_cast<int>(std::min<Index>(4 * n, 1 << 30)));
  const bool precond = static_cast<bool>(opt.preconditioner);
  const bool warm = opt.x0.size() != 0;

  ws.resize(n, precond);
  const std::optional<double> b_norm =
      detail::begin_solve(b, opt.x0, opt.record_history, maxit, 320, result, solve);
  if (!b_norm) return;
  const double bnorm = *b_norm;
  Vector& x = result.x;
  SolveStats& st = result.stats;
  std::vector<double>& hist = st.residual_history;
  char msg[320];

  // ---- the right-hand side of the iterated system: b, or b − (A + dI) x0 with a warm start ------
  if (warm) {
    const double r0norm = detail::warm_start_residual(op, b, opt.x0, d, x, ws.y, ws.r2, solve);
    if (!std::isfinite(r0norm))
      return solve.finish(Status::non_finite, detail::kOperatorNotFiniteAtStart);
    st.rnorm = st.true_residual_norm = r0norm;
    if (opt.record_history) hist.push_back(r0norm);
    if (detail::start_meets_rtol(r0norm, rtol, bnorm, true, result, solve)) return;
  } else {
    x.setZero();
    ws.r2 = b;
  }

  double beta1 = 0, rhs_norm = 0;
  if (precond) {
    const auto start = detail::precondition_start(opt.preconditioner, ws.r2, ws.z, solve);
    if (!start) return;
    beta1 = start->norm;
    rhs_norm = beta1;
    if (warm) {  // ‖b‖ in the same M⁻¹-norm as the residuals, for relres
      opt.preconditioner(b, ws.y);
      const double q = b.dot(ws.y);
      rhs_norm = detail::exact_sum_of_squares(q) || !ws.y.allFinite()
                     ? std::sqrt(std::max(0.0, q))
                     : detail::sqrt_dot_scaled(ConstVectorRef(b), ConstVectorRef(ws.y));
      if (std::isnan(rhs_norm)) rhs_norm = 0;
    }
  } else {
    beta1 = warm ? st.rnorm : bnorm;
    rhs_norm = bnorm;
  }
  if (!warm && opt.record_history) hist.push_back(beta1);

  ws.r1.setZero();
  ws.w.setZero();
  ws.wl.setZero();
  ws.wl2.setZero();
  ws.v = (precond ? ws.z : ws.r2) / beta1;

  // ---- the iterations ---------------------------------------------------------------------------
  detail::QlpState s(beta1, rhs_norm);
  s.gamma_floor = 10 * std::sqrt(static_cast<double>(n)) * detail::kEps;
  QlpStop flag = QlpStop::running;
  while (flag == QlpStop::running) {
    ++s.itn;
    flag = detail::lanczos_step(op, d, opt.preconditioner, ws, s, solve);
    if (flag != QlpStop::running) break;
    // β₂ = 0 in exact arithmetic; in floating point r2 = A v − α v is a rounding error, and
    // whether it comes out exactly 0 depends on whether the build fuses the update into an FMA.
    // At β₂ ≤ eps |α₁|, x = b / α₁ already has a relative residual at rounding level.
    if (s.itn == 1 && s.betan <= detail::kEps * std::abs(s.alfa) && !precond) {
      flag = detail::first_step_eigenvector(ws, x, s, beta1);
      if (opt.record_history) hist.push_back(s.rnorm);
      break;
    }
    detail::left_reflections(s);
    detail::right_reflections(s);
    flag = detail::solve_last_components(s, opt.maxxnorm);

    // Update w and x; the next Lanczos vector v_{k+1} is formed in the same pass.
    const double inv_betan = s.betan > 0 ? 1.0 / s.betan : 0.0;
    const double* src = precond ? ws.z.data() : ws.r2.data();
    if (s.acond < opt.trancond && flag == QlpStop::running && !s.dropped && s.qlpiter == 0) {
      detail::minres_update(ws, x, src, inv_betan, opt.maxxnorm, s, flag);
    } else {
      ++s.qlpiter;
      if (s.qlpiter == 1) detail::switch_to_qlp_directions(ws, x, s);
      detail::qlp_update(ws, x, src, inv_betan, s);
    }

    detail::next_right_reflection(s);
    detail::estimate_norms(s);
    flag = detail::stopping_tests(s, flag, maxit, rtol, beta1, opt);
    if (!detail::back_up(s, flag) && opt.record_history) hist.push_back(s.rnorm);

    if (opt.callback) {
      const IterationInfo info{
          s.backed_up ? s.itn - 1 : s.itn, s.rnorm, s.xnorm, s.anorm, s.acond, x};
      if (opt.callback(info) && flag == QlpStop::running) flag = QlpStop::user;
    }
  }

  // ---- statistics, direct residuals at exit, status ---------------------------------------------
  const bool failed_input = flag == QlpStop::operator_non_finite ||
                            flag == QlpStop::preconditioner_non_finite ||
                            flag == QlpStop::preconditioner_indefinite;
  int iters = s.itn;
  int qlp = s.qlpiter;
  if (failed_input) {
    // The failing iteration did not complete; x is the last finite iterate.
    iters = s.itn - 1;
  } else if (s.backed_up) {
    iters = s.itn - 1;
    if (qlp > 0) --qlp;
  }
  st.iterations = std::max(iters, 0);
  st.qlp_iterations = std::max(qlp, 0);
  st.minres_iterations = st.iterations - st.qlp_iterations;
  st.rnorm = s.rnorm;
  st.arnorm = s.arnorml;
  st.anorm = s.anorm;
  st.acond = s.acond;
  st.xnorm = failed_input ? detail::norm_of(x) : s.xnorm;

  if (failed_input) {
    if (flag == QlpStop::preconditioner_indefinite) {
      std::snprintf(msg, sizeof msg,
                    "the preconditioner is not positive definite (r'M^-1 r < 0) at iteration %d",
                    s.itn);
      return solve.finish(Status::breakdown, msg);
    }
    const detail::KrylovStop stop = flag == QlpStop::preconditioner_non_finite
                                        ? detail::KrylovStop::preconditioner_non_finite
                                        : detail::KrylovStop::operator_non_finite;
    return solve.finish(detail::status_of(stop), detail::message_of(stop, s.itn, msg));
  }

  double relres_true = -1, relares_true = -1;
  bool ls_eps_true = false;
  if (opt.verify_at_exit) {
    Vector& r = ws.y;
    Vector& ar = ws.r1;
    const double rn = detail::exit_residual(op, b, x, d, r, solve);
    solve.apply(op, r, ar);
    const double* rp = r.data();
    double* arp = ar.data();
    const double aa = detail::fused_sum(n, [&](Index i) {
      const double t = arp[i] + d * rp[i];
      arp[i] = t;
      return t * t;
    });
    const double arn = detail::norm_from_sum_of_squares(aa, ar);
    if (!std::isfinite(rn) || !std::isfinite(arn))
      return solve.finish(Status::non_finite, detail::kOperatorNotFiniteAtExit);
    st.true_residual_norm = rn;
    st.arnorm = arn;
    st.xnorm = detail::norm_of(x);
    relres_true = st.true_residual_norm / (s.anorm * st.xnorm + bnorm);
    relares_true = st.true_residual_norm > 0 && s.anorm > 0
                       ? st.arnorm / (s.anorm * st.true_residual_norm)
                       : 0.0;
    // (A + dI) r at the rounding level of computing it from x: the normal equations hold to
    // machine precision (the least-squares counterpart of relres ≤ eps; attainable where relAres
    // ≤ rtol is not, when r is small because b is almost in the range).
    ls_eps_true = st.arnorm <= s.gamma_floor * s.anorm * (s.anorm * st.xnorm + bnorm);
  } else {
    st.xnorm = detail::norm_of(x);
  }

  auto [status, text] = detail::qlp_status(flag, opt.verify_at_exit);
  // A least-squares status needs x to be the minimum-length candidate: u_k was left out, or the
  // last direction is not near-null (then x has no long component along a null vector).
  const bool min_length = s.dropped || std::abs(s.gama) > std::sqrt(detail::kEps) * s.anorm;
  if (opt.verify_at_exit && detail::upgradable(flag)) {
    if (relres_true <= rtol) {
      status = Status::solved_rtol;
      std::snprintf(msg, sizeof msg,
                    "a solution to (A + dI) x = b found, given rtol (direct residual check at "
                    "exit; the loop stopped on %s)",
                    text);
      text = msg;
    } else if (min_length && relares_true <= rtol) {
      status = Status::least_squares_rtol;
      std::snprintf(msg, sizeof msg,
                    "minimum-length least-squares solution, given rtol (direct ||(A + dI) r|| "
                    "check at exit; the loop stopped on %s)",
                    text);
      text = msg;
    } else if (min_length && ls_eps_true) {
      status = Status::least_squares_eps;
      std::snprintf(msg, sizeof msg,
                    "minimum-length least-squares solution, given eps (direct ||(A + dI) r|| "
                    "check at exit; the loop stopped on %s)",
                    text);
      text = msg;
    }
  }
  solve.finish(status, text);
}

/// MINRES-QLP with a caller-owned workspace (reused across solves).
template <LinearOperator Op>
SolveResult minres_qlp(const Op& op, ConstVectorRef b, const MinresQlpOptions& options,
                       MinresQlpWorkspace& workspace) {
  SolveResult result;
  minres_qlp(op, b, options, workspace, result);
  return result;
}

/// MINRES-QLP for (A + options.damping I) x = b.
template <LinearOperator Op>
SolveResult minres_qlp(const Op& op, ConstVectorRef b, const MinresQlpOptions& options = {}) {
  MinresQlpWorkspace workspace;
  return minres_qlp(op, b, options, workspace);
}

}  // namespace fisherkit::solvers
