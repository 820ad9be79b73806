// The exact low-rank solve of s JᵀJ + d I through the m × m Gram matrix (woodbury.hpp), J taken
// through the source's products and Gram, so a Fisher source never forms it.
#include "exact_method.hpp"
#include "fisherkit/solvers/woodbury.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo woodbury_method{
    "woodbury",
    "exact low-rank solve of s J^T J + d I through the Gram matrix J J^T (needs J or its Gram)",
    {Input::gram},
    /*exact=*/true,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/true,
    [](const MethodSettings& settings) {
      return detail::make_exact(woodbury_method, [steps = settings.refinement_steps](
                                                     SystemSource& s, ConstVectorRef b, double d) {
        WoodburyOptions o;
        o.scale = s.factor_scale();
        o.refinement_steps = steps;
        return woodbury_solve(SourceFactor(s), b, d, o);
      });
    }};

}  // namespace fisherkit::solvers
