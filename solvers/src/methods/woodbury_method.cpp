// The exact low-rank solve of s JᵀJ + d I through the m × m Gram matrix (woodbury.hpp), J taken
// through the source's products and Gram, so a Fisher source never forms it. The Gram, its factor
// and the solution keep their storage across solves (WoodburyWorkspace): one NG update of the
// LunarLander net (m = 512) otherwise spent most of its time faulting in fresh pages.
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/method_registry.hpp"
#include "fisherkit/solvers/woodbury.hpp"

namespace fisherkit::solvers {

namespace {

class WoodburyMethod final : public SolveMethod {
 public:
  WoodburyMethod(const MethodInfo& info, int refinement_steps)
      : SolveMethod(info), refinement_steps_(refinement_steps) {}

  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    const detail::Stopwatch clock;
    choose_input(system);
    WoodburyOptions o;
    o.scale = system.factor_scale();
    o.refinement_steps = refinement_steps_;
    const SourceFactor factor(system);
    WoodburySolver<SourceFactor> solver(factor, o, workspace_);
    // A gradient handed with its cotangent: x = Jᵀ (s J Jᵀ + d I)⁻¹ c, one product fewer.
    if (const Vector* c = system.rhs_cotangent(b))
      solver.solve_cotangent(*c, damping, result);
    else
      solver.solve(b, damping, result);
    result.stats.seconds = clock.seconds();
  }

 private:
  int refinement_steps_;
  WoodburyWorkspace workspace_;
};

}  // namespace

extern constinit const MethodInfo woodbury_method{
    "woodbury",
    "exact low-rank solve of s J^T J + d I through the Gram matrix J J^T (needs J or its Gram)",
    {Input::gram},
    /*exact=*/true,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/true,
    [](const MethodSettings& settings) -> std::unique_ptr<SolveMethod> {
      return std::make_unique<WoodburyMethod>(woodbury_method, settings.refinement_steps);
    }};

}  // namespace fisherkit::solvers
