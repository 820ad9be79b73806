// The symmetric eigendecomposition of the explicit A: the minimum-length solution, singular A
// included (the ground truth the other methods are judged by).
#include "exact_method.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo eigen_method{
    "eigen",
    "symmetric eigendecomposition (minimum-length solution)",
    {Input::matrix},
    /*exact=*/true,
    /*singular_ok=*/true,
    /*needs_positive_damping=*/false,
    [](const MethodSettings&) {
      return detail::make_exact(eigen_method, [](SystemSource& s, ConstVectorRef b, double d) {
        return eigen_solve(s.matrix(), b, d);
      });
    }};

}  // namespace fisherkit::solvers
