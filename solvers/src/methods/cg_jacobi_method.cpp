// CG preconditioned by Jacobi's M = diag(A) + d I (cg.hpp), the diagonal asked of the source on
// every solve: for a Fisher, diag(F) from per-sample Jacobian squares, J never formed. It evens
// out the scales of the parameters (weights fed by large inputs against biases), which is where
// F + d I's spread of eigenvalues comes from when d is small.
#include "krylov_methods.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo cg_jacobi_method{
    "cg-jacobi",
    "CG preconditioned by the exact diagonal, M = diag(A) + d I (needs products and A's diagonal)",
    {Input::diagonal},
    /*exact=*/false,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) {
      return detail::make_cg(cg_jacobi_method, s, detail::Preconditioning::jacobi);
    }};

}  // namespace fisherkit::solvers
