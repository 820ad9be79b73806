// MINRES-QLP preconditioned by Jacobi's M = diag(A) + d I (minres_qlp.hpp), the diagonal asked of
// the source on every solve. Its stopping tests then measure residuals in the M⁻¹-norm, and on a
// singular system the length it minimises is that of the preconditioned unknown M^½ x.
#include "fisherkit/solvers/minres_qlp.hpp"
#include "krylov_methods.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo minres_qlp_jacobi_method{
    "minres-qlp-jacobi",
    "MINRES-QLP preconditioned by the exact diagonal, M = |diag(A) + d I| (products and A's "
    "diagonal)",
    {Input::diagonal},
    /*exact=*/false,
    /*singular_ok=*/true,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) {
      MinresQlpOptions o;
      if (s.maxxnorm) o.maxxnorm = *s.maxxnorm;
      if (s.acondlim) o.acondlim = *s.acondlim;
      if (s.trancond) o.trancond = *s.trancond;
      return detail::make_krylov<MinresQlpWorkspace>(
          minres_qlp_jacobi_method, s, std::move(o),
          [](const auto& op, ConstVectorRef b, const MinresQlpOptions& options,
             MinresQlpWorkspace& ws, SolveResult& r) { minres_qlp(op, b, options, ws, r); },
          detail::Preconditioning::jacobi);
    }};

}  // namespace fisherkit::solvers
