// The explicit inverse as LAPACK computes it (dgetrf + dgetri, lapack_inverse.hpp), then
// x = (A + d I)⁻¹ b: the optimised-library counterpart of gauss-jordan, the paper's inverse.
#include "exact_method.hpp"
#include "fisherkit/solvers/lapack_inverse.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo lapack_inverse_method{
    "lapack-inverse",
    "LAPACK LU inverse (dgetrf + dgetri; numpy.linalg.inv's LU), then x = A^-1 b",
    {Input::matrix},
    /*exact=*/true,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings&) {
      // The inverse's storage is kept across solves (see lapack_inverse).
      return detail::make_exact(
          lapack_inverse_method,
          [inverse = InverseResult()](SystemSource& s, ConstVectorRef b, double d) mutable {
            return lapack_inverse_solve(s.matrix(), b, d, inverse);
          });
    }};

}  // namespace fisherkit::solvers
