// Dense Cholesky of the explicit A + d I (Eigen).
#include "exact_method.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"

namespace fisherkit::solvers {

extern const MethodInfo cholesky_method{"cholesky",
                                        "dense Cholesky of the explicit A + d I",
                                        {Input::matrix},
                                        /*exact=*/true,
                                        /*singular_ok=*/false,
                                        /*needs_positive_damping=*/false,
                                        [](const MethodSettings&) {
                                          return detail::make_stateless(
                                              cholesky_method,
                                              [](SystemSource& s, ConstVectorRef b, double d) {
                                                return dense_cholesky(s.matrix(), b, d);
                                              });
                                        }};

}  // namespace fisherkit::solvers
