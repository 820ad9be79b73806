// Conjugate gradients on the source's products (cg.hpp), its workspace kept across solves.
#include "fisherkit/solvers/cg.hpp"
#include "krylov_methods.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo cg_method{
    "cg",
    "conjugate gradients: SPD systems (nonpositive curvature is a status, never convergence)",
    {Input::products},
    /*exact=*/false,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) {
      return detail::make_krylov<CgWorkspace>(
          cg_method, s, CgOptions{},
          [](const auto& op, ConstVectorRef b, const CgOptions& options, CgWorkspace& ws,
             SolveResult& r) { cg(op, b, options, ws, r); });
    }};

}  // namespace fisherkit::solvers
