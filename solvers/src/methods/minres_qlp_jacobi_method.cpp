// MINRES-QLP preconditioned by Jacobi's M = diag(A) + d I (minres_qlp.hpp), the diagonal asked of
// the source on every solve. Its stopping tests then measure residuals in the M⁻¹-norm, and on a
// singular system the length it minimises is that of the preconditioned unknown M^½ x.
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
      return detail::make_minres_qlp(minres_qlp_jacobi_method, s, detail::Preconditioning::jacobi);
    }};

}  // namespace fisherkit::solvers
