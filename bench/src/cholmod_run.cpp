#include "cholmod_run.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/cholmod_cholesky.hpp>

namespace fisherkit::bench::detail {

MethodRun CholmodRun::run(const FisherSystem& s) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  const Eigen::MatrixXd j = op.jacobian();
  // scale = β²/n: F averages over the n samples, not over J's n·k rows.
  solvers::CholmodCholesky chol = solvers::CholmodCholesky::from_factor(j, op.scale());
  MethodRun run{chol.solve(s.grad, s.damping), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
