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
//   the same with rtol = eps                              → solved_eps / least_squares_eps (3, 4)
//   ‖A‖ ‖x‖ eps ≥ ‖b‖ (x is an eigenvector)                → eigenvector        (flag 5)
//   ‖x‖ ≥ maxxnorm, Acond ≥ acondlim, k = maxit            → xnorm_limit, acond_limit,
//   max_iterations |γ_k| ≤ eps ‖A‖ (T_k numerically singular)             → singular (flag 9)
// where ‖A‖, ‖x‖ and Acond are the method's estimates and, with a preconditioner M, norms of r are
// M⁻¹-norms. On the LS, Acond and (LS-like) xnorm exits the reference "backs up": the iteration
// count and the rnorm / Acond estimates are those of the previous iterate, and the new component
// u_k is dropped, so x stays the minimum-length iterate. With `verify_at_exit` (default) r = b − (A
// + dI) x and (A + dI) r are computed directly at the end (two operator applications, as the SOL
// codes do); when the loop ended on acond_limit, singular, max_iterations or an exhausted Lanczos
// process (β_{k+1} ≤ eps ‖A‖) and these direct residuals pass the relres or relAres test, the
// status says so (solved_rtol / least_squares_rtol).
//
// Warm start: with x0 the solver iterates on the correction system (A + dI) Δ = b − (A + dI) x0 and
// returns x = x0 + Δ. The tolerance stays relative to ‖b‖ (not to ‖b − (A + dI) x0‖): relres uses
// ‖A‖ ‖Δ‖ + ‖b‖ in its denominator, and if ‖b − (A + dI) x0‖ ≤ rtol ‖b‖ already, x0 is returned
// after 0 iterations. b = 0 returns x = 0 (even with x0) after 0 iterations.

#include "fisherkit/solvers/detail/vector_kernels.hpp"
#include "fisherkit/solvers/krylov_common.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers {

struct MinresQlpOptions {
  /// Solve (A + damping I) x = b; the shift is applied inside the Lanczos step. Must be ≥ 0.
  double damping = 0;
  /// Tolerance of the relres and relAres tests (see the header comment). The SOL codes default to
  /// eps; 1e-10 suits an inner natural-gradient solve.
  double rtol = 1e-10;
  /// Iteration cap; default 4 n (the SOL default). Must be positive.
  std::optional<int> maxit;
  /// Stop when the ‖x‖ estimate reaches this bound (SOL default 1e7).
  double maxxnorm = 1e7;
  /// Stop when the condition estimate reaches this bound (SOL default 1e15).
  double acondlim = 1e15;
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
  lanczos_end,             // F90 istop 1: β_{k+1} ≤ eps ‖A‖, the Krylov space is invariant
  operator_non_finite,
  preconditioner_non_finite,
  preconditioner_indefinite,
  user,
};

}  // namespace detail

/// In-place MINRES-QLP: writes into `result` (reusing its storage) with scratch from `ws`.
template <LinearOperator Op>
void minres_qlp(const Op& op, ConstVectorRef b, const MinresQlpOptions& opt, MinresQlpWorkspace& ws,
                SolveResult& result) {
  using detail::QlpStop;
  using Index = Eigen::Index;
  const auto t_start = std::chrono::steady_clock::now();
  const Index n = op.size();
  detail::check_krylov_arguments("minres_qlp", n, b.size(), opt.x0, opt.damping, opt.rtol,
                                 opt.maxit);
  if (!(opt.maxxnorm > 0) || !(opt.acondlim > 0) || !(opt.trancond >= 0))
    throw std::invalid_argument("minres_qlp: maxxnorm and acondlim must be > 0, trancond >= 0");

  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double d = opt.damping;
  const double rtol = opt.rtol;
  const int maxit = opt.maxit.value_or(static_cast<int>(std::min<Index>(4 * n, 1 << 30)));
  const bool precond = static_cast<bool>(opt.preconditioner);
  const bool warm = opt.x0.size() != 0;

  ws.resize(n, precond);
  Vector& x = result.x;
  x.resize(n);
  detail::reset_stats(result.stats);
  SolveStats& st = result.stats;
  std::vector<double>& hist = st.residual_history;
  if (opt.record_history) hist.reserve(static_cast<std::size_t>(maxit) + 1);
  result.message.reserve(200);
  std::int64_t napps = 0;
  char msg[200];

  auto finish = [&](Status s, const char* text) {
    result.status = s;
    result.message.assign(text);
    st.operator_applications = napps;
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };

  // ---- input checks and the right-hand side of the iterated system -------------------------
  if (!b.allFinite()) {
    x.setZero();
    return finish(Status::non_finite, "right-hand side b is not finite");
  }
  if (warm && !opt.x0.allFinite()) {
    x.setZero();
    return finish(Status::non_finite, "warm start x0 is not finite");
  }
  const double bnorm = b.norm();
  if (bnorm == 0) {
    x.setZero();
    if (opt.record_history) hist.push_back(0.0);
    return finish(Status::zero_rhs, "b = 0: the exact solution is x = 0");
  }

  Vector& v = ws.v;
  Vector& z = ws.z;
  double* const xp = x.data();
  if (warm) {
    x = opt.x0;
    op.apply(x, ws.y);
    ++napps;
    const double* yp = ws.y.data();
    const double* bp = b.data();
    double* r2p = ws.r2.data();
    const double rr = detail::fused_sum(n, [&](Index i) {
      const double t = bp[i] - yp[i] - d * xp[i];
      r2p[i] = t;
      return t * t;
    });
    if (!std::isfinite(rr))
      return finish(Status::non_finite, "operator output is not finite at iteration 0");
    const double r0norm = std::sqrt(rr);
    st.rnorm = st.true_residual_norm = r0norm;
    if (opt.record_history) hist.push_back(r0norm);
    if (r0norm <= rtol * bnorm) {
      st.xnorm = x.norm();
      return finish(r0norm == 0 ? Status::solved_eps : Status::solved_rtol,
                    "the warm start x0 already satisfies ||b - (A + dI) x0|| <= rtol ||b||");
    }
  } else {
    x.setZero();
    ws.r2 = b;
  }

  double beta1 = 0, rhs_norm = 0;
  if (precond) {
    opt.preconditioner(ws.r2, z);
    const double q = ws.r2.dot(z);
    if (!std::isfinite(q))
      return finish(Status::non_finite, "preconditioner output is not finite at iteration 0");
    if (q <= 0)
      return finish(Status::breakdown,
                    "the preconditioner is not positive definite (r'M^-1 r <= 0 at iteration 0)");
    beta1 = std::sqrt(q);
    rhs_norm = beta1;
    if (warm) {  // ‖b‖ in the same M⁻¹-norm as the residuals, for relres
      opt.preconditioner(b, ws.y);
      rhs_norm = std::sqrt(std::max(0.0, b.dot(ws.y)));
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
  v = (precond ? z : ws.r2) / beta1;

  // ---- scalar state, named as in the reference codes ------------------------------------------
  int itn = 0, qlpiter = 0;
  QlpStop flag = QlpStop::running;
  double beta = 0, betan = beta1, betal = 0, alfa = 0;
  double tau = 0, taul = 0, taul2 = 0, phi = beta1;
  double cs = -1, sn = 0, cr1 = -1, sr1 = 0, cr2 = -1, sr2 = 0;
  double dltan = 0, eplnn = 0, epln = 0, dlta = 0, dlta_qlp = 0, gbar = 0;
  double gama = 0, gamal = 0, gamal2 = 0, gama_tmp = 0;
  double eta = 0, etal = 0, etal2 = 0, vepln = 0, veplnl = 0, veplnl2 = 0;
  double u = 0, ul = 0, ul2 = 0, ul3 = 0, ul4 = 0;
  double xnorm = 0, xl2norm = 0, anorm = 0, acond = 1, gmin = 0, gminl = 0;
  double rnorm = beta1, relres = rnorm / rhs_norm, relresl = 0, relAresl = 0;
  double gamal_qlp = 0, vepln_qlp = 0, gama_qlp = 0, ul_qlp = 0, u_qlp = 0;
  double acondl = 1, rnorml = rnorm, arnorml = 0;
  bool likels = false, backed_up = false, x_not_updated = false;

  while (flag == QlpStop::running) {
    ++itn;
    // Lanczos step: y = (A + dI) v − (β_k/β_{k−1}) r1 − (α_k/β_k) r2, in two fused passes.
    betal = beta;
    beta = betan;
    op.apply(v, ws.y);
    ++napps;
    {
      const double c1 = itn >= 2 ? beta / betal : 0.0;
      const double* vp = v.data();
      const double* r1p = ws.r1.data();
      double* yp = ws.y.data();
      alfa = detail::fused_sum(n, [&](Index i) {
        const double t = yp[i] + d * vp[i] - c1 * r1p[i];
        yp[i] = t;
        return vp[i] * t;
      });
      if (!std::isfinite(alfa)) {
        flag = QlpStop::operator_non_finite;
        break;
      }
      const double c2 = alfa / beta;
      const double* r2p = ws.r2.data();
      const double yy = detail::fused_sum(n, [&](Index i) {
        const double t = yp[i] - c2 * r2p[i];
        yp[i] = t;
        return t * t;
      });
      ws.r1.swap(ws.r2);  // r1 ← r2, r2 ← y, y ← free
      ws.r2.swap(ws.y);
      double bsq = yy;
      if (precond) {
        opt.preconditioner(ws.r2, z);
        bsq = ws.r2.dot(z);
        if (!std::isfinite(bsq)) {
          flag =
              std::isfinite(yy) ? QlpStop::preconditioner_non_finite : QlpStop::operator_non_finite;
          break;
        }
        if (bsq < 0) {
          flag = QlpStop::preconditioner_indefinite;
          break;
        }
      } else if (!std::isfinite(bsq)) {
        flag = QlpStop::operator_non_finite;
        break;
      }
      betan = std::sqrt(bsq);
    }

    if (itn == 1 && betan == 0 && !precond) {
      // b is an eigenvector of A + dI (r1 now holds the initial residual): x = b / α₁ exactly,
      // or (A + dI) b = 0 and x = 0 is the minimum-length least-squares solution.
      if (alfa == 0) {
        flag = QlpStop::ab_zero;
        rnorm = beta1;
      } else {
        x += ws.r1 / alfa;
        flag = QlpStop::beta2_zero_eigenvector;
        rnorm = 0;
      }
      anorm = std::abs(alfa);
      xnorm = x.norm();
      if (opt.record_history) hist.push_back(rnorm);
      break;
    }
    const double pnorm = itn == 1 ? std::hypot(alfa, betan) : detail::norm3(beta, alfa, betan);

    // Previous left reflection Q_{k−1}, then the current one Q_k.
    const double dbar = dltan;
    dlta = cs * dbar + sn * alfa;
    epln = eplnn;
    gbar = sn * dbar - cs * alfa;
    eplnn = sn * betan;
    dltan = -cs * betan;
    dlta_qlp = dlta;
    gamal2 = gamal;
    gamal = gama;
    detail::sym_ortho(gbar, betan, cs, sn, gama);
    gama_tmp = gama;
    taul2 = taul;
    taul = tau;
    tau = cs * phi;
    phi = sn * phi;

    // Previous right reflection P_{k−2,k}, then the current one P_{k−1,k}.
    if (itn > 2) {
      veplnl2 = veplnl;
      etal2 = etal;
      etal = eta;
      const double dlta_tmp = sr2 * vepln - cr2 * dlta;
      veplnl = cr2 * vepln + sr2 * dlta;
      dlta = dlta_tmp;
      eta = sr2 * gama;
      gama = -cr2 * gama;
    }
    if (itn > 1) {
      double r = 0;
      detail::sym_ortho(gamal, dlta, cr1, sr1, r);
      gamal = r;
      vepln = sr1 * gama;
      gama = -cr1 * gama;
    }

    // Forward substitution for the last three components of u (L_k u = t); xnorm from them.
    ul4 = ul3;
    ul3 = ul2;
    if (itn > 2) ul2 = (taul2 - etal2 * ul4 - veplnl2 * ul3) / gamal2;
    if (itn > 1) ul = (taul - etal * ul3 - veplnl * ul2) / gamal;
    const double xnorm_tmp = detail::norm3(xl2norm, ul2, ul);
    // "Looks like least squares": the lagged ‖A r‖ test is ahead of the residual test. The
    // residual is measured against ‖b‖ alone (the reference divides by ‖A‖ ‖x‖ + ‖b‖ too, which
    // shrinks exactly when a near-null component makes x explode, hiding the LS character).
    likels = relAresl < rnorm / rhs_norm;
    // A diagonal of L at rounding level relative to ‖A‖ means T_k is numerically singular: drop
    // the component (scale-invariant form of the reference's |γ| > eps test).
    const double gama_floor = eps * std::max(anorm, pnorm);
    if (std::abs(gama) > gama_floor && xnorm_tmp < opt.maxxnorm) {
      u = (tau - eta * ul2 - vepln * ul) / gama;
      if (std::hypot(xnorm_tmp, u) > opt.maxxnorm && likels) {
        u = 0;
        flag = QlpStop::xnorm;
      }
    } else {
      u = 0;
      flag = QlpStop::singular;
    }
    xl2norm = std::hypot(xl2norm, ul2);
    xnorm = detail::norm3(xl2norm, ul, u);

    // Update w and x; the next Lanczos vector v_{k+1} is formed in the same pass.
    const double inv_betan = betan > 0 ? 1.0 / betan : 0.0;
    const double* src = precond ? z.data() : ws.r2.data();
    double* vp = v.data();
    if (acond < opt.trancond && flag == QlpStop::running && qlpiter == 0) {
      const double s = gama_tmp > 0 ? 1.0 / gama_tmp : 0.0;
      double step = tau;
      if (!(xnorm < opt.maxxnorm)) {
        step = 0;  // x would grow past maxxnorm: keep x_{k−1}
        flag = QlpStop::xnorm;
        x_not_updated = true;
      }
      const double* wlp = ws.wl.data();  // w_{k−2}
      const double* wp = ws.w.data();    // w_{k−1}
      double* wl2p = ws.wl2.data();      // w_{k−3}, no longer needed: receives w_k
      const double e = epln, dq = dlta_qlp;
      detail::fused_for(n, [&](Index i) {
        const double wn = (vp[i] - e * wlp[i] - dq * wp[i]) * s;
        wl2p[i] = wn;
        xp[i] += step * wn;
        vp[i] = src[i] * inv_betan;
      });
      ws.wl2.swap(ws.wl);  // (wl2, wl, w) ← (w_{k−2}, w_{k−1}, w_k)
      ws.wl.swap(ws.w);
    } else {
      ++qlpiter;
      double* wp = ws.w.data();
      double* wlp = ws.wl.data();
      double* xl2p = ws.wl2.data();  // from the first QLP step on, wl2's storage holds x_{k−2}
      if (qlpiter == 1) {
        // Turn the MINRES directions into QLP ones, with quantities saved last iteration.
        if (itn > 1) {
          const double a = gamal_qlp, bq = vepln_qlp, g = gama_qlp, c1 = ul_qlp, c0 = u_qlp;
          const bool rebuild_wl = itn > 2;
          detail::fused_for(n, [&](Index i) {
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
      const double c_1 = cr1, s_1 = sr1, c_2 = cr2, s_2 = sr2, a2 = ul2, a1 = ul, a0 = u;
      if (itn == 1) {
        detail::fused_for(n, [&](Index i) {
          const double w2n = wlp[i];
          const double w1n = s_1 * vp[i];
          const double w0n = -c_1 * vp[i];
          wlp[i] = w1n;
          wp[i] = w0n;
          xl2p[i] += a2 * w2n;
          xp[i] = xl2p[i] + a1 * w1n + a0 * w0n;
          vp[i] = src[i] * inv_betan;
        });
      } else if (itn == 2) {
        detail::fused_for(n, [&](Index i) {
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
        detail::fused_for(n, [&](Index i) {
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

    // Next right reflection P_{k−1,k+1}; keep what a later switch to QLP needs.
    const double gamal_tmp = gamal;
    detail::sym_ortho(gamal_tmp, eplnn, cr2, sr2, gamal);
    gamal_qlp = gamal_tmp;
    vepln_qlp = vepln;
    gama_qlp = gama;
    ul_qlp = ul;
    u_qlp = u;

    // Norm estimates.
    const double abs_gama = std::abs(gama);
    anorm = std::max({anorm, pnorm, gamal, abs_gama});
    if (itn == 1) {
      gmin = gama;
      gminl = gmin;
    } else {
      const double gminl2 = gminl;
      gminl = gmin;
      gmin = std::min({gminl2, gamal, abs_gama});
    }
    acondl = acond;
    acond = gmin > 0 ? anorm / gmin : std::numeric_limits<double>::infinity();
    rnorml = rnorm;
    relresl = relres;
    if (flag != QlpStop::singular) rnorm = phi;
    relres = rnorm / (anorm * xnorm + rhs_norm);
    const double rootl = std::hypot(gbar, dltan);
    arnorml = rnorml * rootl;
    relAresl = anorm > 0 ? rootl / anorm : 0.0;

    // Stopping tests, lowest priority first so that later ones override (minresQLP.m).
    if (flag == QlpStop::running || flag == QlpStop::singular) {
      if (betan <= eps * anorm) flag = QlpStop::lanczos_end;
      if (itn >= maxit) flag = QlpStop::maxit;
      if (acond >= opt.acondlim) flag = QlpStop::acond;
      if (xnorm >= opt.maxxnorm) flag = QlpStop::xnorm;
      if (anorm * xnorm * eps >= beta1) flag = QlpStop::eigenvector;
      if (1 + relAresl <= 1) flag = QlpStop::ls_eps;
      if (1 + relres <= 1) flag = QlpStop::solved_eps;
      if (relAresl <= rtol) flag = QlpStop::ls_rtol;
      if (relres <= rtol) flag = QlpStop::solved_rtol;
    }
    // Back up on exits that judge the previous iterate: report it, not this one.
    if (flag == QlpStop::ls_rtol || flag == QlpStop::ls_eps || flag == QlpStop::acond ||
        (flag == QlpStop::xnorm && (likels || x_not_updated))) {
      backed_up = true;
      acond = acondl;
      rnorm = rnorml;
      relres = relresl;
    } else if (opt.record_history) {
      hist.push_back(rnorm);
    }

    if (opt.callback) {
      const IterationInfo info{backed_up ? itn - 1 : itn, rnorm, xnorm, anorm, acond, x};
      if (opt.callback(info) && flag == QlpStop::running) flag = QlpStop::user;
    }
  }

  // ---- statistics, direct residuals at exit, status ---------------------------------------------
  const bool failed_input = flag == QlpStop::operator_non_finite ||
                            flag == QlpStop::preconditioner_non_finite ||
                            flag == QlpStop::preconditioner_indefinite;
  int iters = itn;
  int qlp = qlpiter;
  if (failed_input) {
    // The failing iteration did not complete; x is the last finite iterate.
    iters = itn - 1;
  } else if (backed_up) {
    iters = itn - 1;
    if (qlp > 0) --qlp;
  }
  st.iterations = std::max(iters, 0);
  st.qlp_iterations = std::max(qlp, 0);
  st.minres_iterations = st.iterations - st.qlp_iterations;
  st.rnorm = rnorm;
  st.arnorm = arnorml;
  st.anorm = anorm;
  st.acond = acond;
  st.xnorm = failed_input ? x.norm() : xnorm;

  if (failed_input) {
    const char* what = flag == QlpStop::preconditioner_indefinite
                           ? "the preconditioner is not positive definite (r'M^-1 r < 0)"
                       : flag == QlpStop::preconditioner_non_finite
                           ? "preconditioner output is not finite"
                           : "operator output is not finite";
    std::snprintf(msg, sizeof msg, "%s at iteration %d", what, itn);
    return finish(
        flag == QlpStop::preconditioner_indefinite ? Status::breakdown : Status::non_finite, msg);
  }

  double relres_true = -1, relares_true = -1;
  if (opt.verify_at_exit) {
    Vector& r = ws.y;
    Vector& ar = ws.r1;
    op.apply(x, r);
    ++napps;
    const double* bp = b.data();
    double* rp = r.data();
    const double rr = detail::fused_sum(n, [&](Index i) {
      const double t = bp[i] - rp[i] - d * xp[i];
      rp[i] = t;
      return t * t;
    });
    op.apply(r, ar);
    ++napps;
    const double* arp = ar.data();
    const double aa = detail::fused_sum(n, [&](Index i) {
      const double t = arp[i] + d * rp[i];
      return t * t;
    });
    if (!std::isfinite(rr) || !std::isfinite(aa)) {
      st.operator_applications = napps;
      return finish(Status::non_finite, "operator output is not finite at the exit residual check");
    }
    st.true_residual_norm = std::sqrt(rr);
    st.arnorm = std::sqrt(aa);
    st.xnorm = x.norm();
    relres_true = st.true_residual_norm / (anorm * st.xnorm + bnorm);
    relares_true =
        st.true_residual_norm > 0 && anorm > 0 ? st.arnorm / (anorm * st.true_residual_norm) : 0.0;
  } else {
    st.xnorm = x.norm();
  }

  Status status = Status::max_iterations;
  const char* text = "";
  switch (flag) {
    case QlpStop::beta2_zero_eigenvector:
      status = Status::eigenvector;
      text = "beta2 = 0: b is an eigenvector of A + dI and x = b / alpha1";
      break;
    case QlpStop::ab_zero:
      status = Status::least_squares_eps;
      text = "(A + dI) b = 0: x = 0 is the minimum-length least-squares solution";
      break;
    case QlpStop::solved_rtol:
      status = Status::solved_rtol;
      text = "a solution to (A + dI) x = b found, given rtol";
      break;
    case QlpStop::solved_eps:
      status = Status::solved_eps;
      text = "a solution to (A + dI) x = b found, given eps";
      break;
    case QlpStop::ls_rtol:
      status = Status::least_squares_rtol;
      text = "minimum-length solution of the singular least-squares problem, given rtol";
      break;
    case QlpStop::ls_eps:
      status = Status::least_squares_eps;
      text = "minimum-length solution of the singular least-squares problem, given eps";
      break;
    case QlpStop::eigenvector:
      status = Status::eigenvector;
      text = "x has converged to an eigenvector of A + dI";
      break;
    case QlpStop::xnorm:
      status = Status::xnorm_limit;
      text = "the estimate of ||x|| reached maxxnorm";
      break;
    case QlpStop::acond:
      status = Status::acond_limit;
      text = "the condition estimate Acond reached acondlim";
      break;
    case QlpStop::maxit:
      status = Status::max_iterations;
      text = "the iteration limit was reached";
      break;
    case QlpStop::singular:
      status = Status::singular;
      text = "the system appears exactly singular (|gamma_k| <= eps ||A||)";
      break;
    case QlpStop::lanczos_end:
      status = opt.verify_at_exit ? Status::breakdown : Status::least_squares_eps;
      text =
          opt.verify_at_exit
              ? "the Lanczos process ended (beta_{k+1} <= eps ||A||) without an acceptable solution"
              : "the Lanczos process ended (beta_{k+1} <= eps ||A||): x is the minimum-length "
                "least-squares solution on an invariant Krylov subspace";
      break;
    case QlpStop::user:
      status = Status::user_stopped;
      text = "stopped by the callback";
      break;
    default: break;
  }
  const bool upgradable = flag == QlpStop::acond || flag == QlpStop::singular ||
                          flag == QlpStop::maxit || flag == QlpStop::lanczos_end;
  if (opt.verify_at_exit && upgradable) {
    if (relres_true <= rtol) {
      status = Status::solved_rtol;
      std::snprintf(msg, sizeof msg,
                    "a solution to (A + dI) x = b found, given rtol (direct residual check at "
                    "exit; the loop stopped on %s)",
                    text);
      text = msg;
    } else if (relares_true <= rtol) {
      status = Status::least_squares_rtol;
      std::snprintf(msg, sizeof msg,
                    "minimum-length least-squares solution, given rtol (direct ||(A + dI) r|| "
                    "check at exit; the loop stopped on %s)",
                    text);
      text = msg;
    }
  }
  finish(status, text);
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
