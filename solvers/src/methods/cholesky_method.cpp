// Dense Cholesky of the explicit A + d I (LAPACK dpotrf / dpotrs, dense_cholesky.hpp). The
// factor's storage is kept across solves: at p in the thousands, fresh p × p memory costs more to
// fault in than a third of the factorisation.
#include "exact_method.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"

namespace fisherkit::solvers {

extern constinit const MethodInfo cholesky_method{
    "cholesky",
    "dense Cholesky of the explicit A + d I (LAPACK dpotrf)",
    {Input::matrix},
    /*exact=*/true,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings&) {
      return detail::make_exact(
          cholesky_method,
          [chol = DenseCholesky()](SystemSource& s, ConstVectorRef b, double d) mutable {
            const Matrix& a = s.matrix();
            detail::require_size(b.size(), a.rows(), "dense_cholesky", "the right-hand side b");
            chol.factorize(a, d);
            return chol.solve(b);
          });
    }};

}  // namespace fisherkit::solvers
