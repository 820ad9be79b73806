// The paper's "true inverse": Gauss-Jordan inversion of the explicit F + d I, then x = A⁻¹ g.
#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/gauss_jordan.hpp>

namespace fisherkit::bench::detail {

MethodRun run_gauss_jordan(const FisherSystem& s) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  const Eigen::MatrixXd f = op.explicit_matrix();
  MethodRun run{solvers::gauss_jordan_solve(f, s.grad, s.damping), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
