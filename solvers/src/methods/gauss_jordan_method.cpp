// The paper's "true inverse": Gauss-Jordan inversion of the explicit A + d I (blocked on dgemm),
// then x = (A + dI)⁻¹ b.
#include "exact_method.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo gauss_jordan_method{
    "gauss-jordan",
    "Gauss-Jordan inverse with partial pivoting (the paper's explicit inverse)",
    {Input::matrix},
    /*exact=*/true,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings&) {
      // The inverse's storage is kept across solves (see gauss_jordan_inverse).
      return detail::make_exact(
          gauss_jordan_method,
          [inverse = InverseResult()](SystemSource& s, ConstVectorRef b, double d) mutable {
            return gauss_jordan_solve(s.matrix(), b, d, inverse);
          });
    }};

}  // namespace fisherkit::solvers
