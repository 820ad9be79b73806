// Conjugate gradients on the source's products (cg.hpp), its workspace kept across solves.
#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/solve_method.hpp"
#include "krylov_methods.hpp"

namespace fisherkit::solvers {
namespace {

class CgMethod final : public SolveMethod {
 public:
  CgMethod(const MethodInfo& info, const MethodSettings& s) : SolveMethod(info) {
    options_.rtol = s.rtol;
    options_.maxit = s.maxit;
    options_.verify_at_exit = s.verify_at_exit;
    options_.x0 = s.x0;
  }
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    options_.damping = damping;
    cg(detail::source_operator(system), b, options_, workspace_, result);
  }

 private:
  CgOptions options_;
  CgWorkspace workspace_;
};

}  // namespace

extern const MethodInfo cg_method{
    "cg",
    "conjugate gradients: SPD systems (nonpositive curvature is a status, never convergence)",
    {Input::products},
    /*exact=*/false,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) -> std::unique_ptr<SolveMethod> {
      return std::make_unique<CgMethod>(cg_method, s);
    }};

}  // namespace fisherkit::solvers
