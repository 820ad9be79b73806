// MINRES-QLP on the source's products (minres_qlp.hpp), its workspace kept across solves.
#include "fisherkit/solvers/minres_qlp.hpp"
#include "fisherkit/solvers/solve_method.hpp"
#include "krylov_methods.hpp"

namespace fisherkit::solvers {
namespace {

class MinresQlpMethod final : public SolveMethod {
 public:
  MinresQlpMethod(const MethodInfo& info, const MethodSettings& s) : SolveMethod(info) {
    options_.rtol = s.rtol;
    options_.maxit = s.maxit;
    options_.verify_at_exit = s.verify_at_exit;
    options_.x0 = s.x0;
    if (s.maxxnorm) options_.maxxnorm = *s.maxxnorm;
    if (s.acondlim) options_.acondlim = *s.acondlim;
    if (s.trancond) options_.trancond = *s.trancond;
  }
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    options_.damping = damping;
    minres_qlp(detail::source_operator(system), b, options_, workspace_, result);
  }

 private:
  MinresQlpOptions options_;
  MinresQlpWorkspace workspace_;
};

}  // namespace

extern const MethodInfo minres_qlp_method{
    "minres-qlp",
    "MINRES-QLP (Choi, Paige & Saunders 2011): symmetric, indefinite and singular included",
    {Input::products},
    /*exact=*/false,
    /*singular_ok=*/true,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) -> std::unique_ptr<SolveMethod> {
      return std::make_unique<MinresQlpMethod>(minres_qlp_method, s);
    }};

}  // namespace fisherkit::solvers
