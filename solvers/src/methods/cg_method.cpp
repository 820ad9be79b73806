// Conjugate gradients on the source's products (cg.hpp), its workspace kept across solves.
#include "fisherkit/solvers/cg.hpp"
#include "krylov_methods.hpp"

namespace fisherkit::solvers {

std::unique_ptr<SolveMethod> detail::make_cg(const MethodInfo& info, const MethodSettings& s,
                                             detail::Preconditioning p) {
  return detail::make_krylov<CgWorkspace>(
      info, s, CgOptions{},
      [](const auto& op, ConstVectorRef b, const CgOptions& options, CgWorkspace& ws,
         SolveResult& r) { cg(op, b, options, ws, r); },
      p);
}

extern constinit const MethodInfo cg_method{
    "cg",
    "conjugate gradients: SPD systems (nonpositive curvature is a status, never convergence)",
    {Input::products},
    /*exact=*/false,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) {
      return detail::make_cg(cg_method, s, detail::Preconditioning::none);
    }};

}  // namespace fisherkit::solvers
