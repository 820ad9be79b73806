// Conjugate gradients on the matrix-free Fisher operator (one JVP and one VJP per product).
#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/cg.hpp>

namespace fisherkit::bench::detail {

MethodRun run_cg(const FisherSystem& s, const KrylovSettings& o) {
  Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  solvers::CgOptions options;
  options.damping = s.damping;
  options.rtol = o.rtol;
  options.maxit = o.maxit;
  options.verify_at_exit = false;  // the study computes the residual with the explicit F
  MethodRun run{solvers::cg(op, s.grad, options), 0};
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench::detail
