// Dense Cholesky of the explicit F + d I, F built from the explicit Jacobian inside the timing.
#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/dense_cholesky.hpp>

namespace fisherkit::bench::detail {

MethodRun run_cholesky(const FisherSystem& s) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  const Eigen::MatrixXd f = op.explicit_matrix();
  MethodRun run{solvers::dense_cholesky(f, s.grad, s.damping), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
