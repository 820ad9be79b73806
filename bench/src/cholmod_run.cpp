#include "cholmod_run.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>

#include <stdexcept>

namespace fisherkit::bench::detail {

MethodRun CholmodRun::run(const FisherSystem& s) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  const Eigen::MatrixXd j = op.jacobian();
  // scale = β²/n: F averages over the n samples, not over J's n·k rows.
  bool ready = false;
  if (chol_) {
    try {
      chol_->replace_factor(j, op.scale());
      ready = true;
    } catch (const std::invalid_argument&) {
      // another network or batch size than the one analysed: analyse afresh below
    }
  }
  if (!ready) chol_.emplace(solvers::CholmodCholesky::from_factor(j, op.scale()));
  MethodRun run{chol_->solve(s.grad, s.damping), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
