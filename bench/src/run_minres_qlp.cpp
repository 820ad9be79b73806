// MINRES-QLP on the matrix-free Fisher operator (one JVP and one VJP per product).
#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/minres_qlp.hpp>

namespace fisherkit::bench::detail {

MethodRun run_minres_qlp(const FisherSystem& s, const KrylovSettings& o) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  solvers::MinresQlpOptions options;
  options.damping = s.damping;
  options.rtol = o.rtol;
  options.maxit = o.maxit;
  // The study measures the residual itself with the explicit F; the solver's own check at exit
  // would add two products the agent's step does not need.
  options.verify_at_exit = false;
  MethodRun run{solvers::minres_qlp(op, s.grad, options), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
