// Woodbury through the layer-wise Gram matrix J Jᵀ: J itself is never formed.
#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/woodbury.hpp>

namespace fisherkit::bench::detail {

MethodRun run_woodbury(const FisherSystem& s) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  const fisher::FisherFactor factor = op.factor();
  solvers::WoodburyOptions options;
  options.scale = factor.scale();  // β²/n: F averages over the n samples, not the n·k rows
  MethodRun run{solvers::woodbury_solve(factor, s.grad, s.damping, options), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
