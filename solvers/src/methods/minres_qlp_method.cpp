// MINRES-QLP on the source's products (minres_qlp.hpp), its workspace kept across solves.
#include "fisherkit/solvers/minres_qlp.hpp"
#include "krylov_methods.hpp"

namespace fisherkit::solvers {

std::unique_ptr<SolveMethod> detail::make_minres_qlp(const MethodInfo& info,
                                                     const MethodSettings& s,
                                                     detail::Preconditioning p) {
  MinresQlpOptions o;
  if (s.maxxnorm) o.maxxnorm = *s.maxxnorm;
  if (s.acondlim) o.acondlim = *s.acondlim;
  if (s.trancond) o.trancond = *s.trancond;
  return detail::make_krylov<MinresQlpWorkspace>(
      info, s, std::move(o),
      [](const auto& op, ConstVectorRef b, const MinresQlpOptions& options, MinresQlpWorkspace& ws,
         SolveResult& r) { minres_qlp(op, b, options, ws, r); },
      p);
}

extern constinit const MethodInfo minres_qlp_method{
    "minres-qlp",
    "MINRES-QLP (Choi, Paige & Saunders 2011): symmetric, indefinite and singular included",
    {Input::products},
    /*exact=*/false,
    /*singular_ok=*/true,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) {
      return detail::make_minres_qlp(minres_qlp_method, s, detail::Preconditioning::none);
    }};

}  // namespace fisherkit::solvers
