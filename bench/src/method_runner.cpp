#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/fisher/fisher_source.hpp>

namespace fisherkit::bench {

std::vector<Method> study_methods() {
  std::vector<Method> m;
  for (Method info : solvers::methods())
    if (info->name != reference_method) m.push_back(info);
  return m;
}

MethodRunner::MethodRunner(solvers::KrylovSettings krylov) : krylov_(krylov) {
  solvers::validate(krylov_);
}
MethodRunner::~MethodRunner() = default;
MethodRunner::MethodRunner(MethodRunner&&) noexcept = default;
MethodRunner& MethodRunner::operator=(MethodRunner&&) noexcept = default;

MethodRun MethodRunner::run(Method method, const FisherSystem& s) {
  auto& built = built_[method->name];
  // The study measures the residual itself with the explicit F, so the Krylov methods skip their
  // exit check, as the agent's stepper does.
  if (!built) built = method->make(solvers::MethodSettings::from(krylov_));
  detail::Stopwatch clock;
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  fisher::FisherSource source(op);
  MethodRun run;
  built->solve(source, s.grad, s.damping, run.result);
  run.seconds = clock.seconds();
  return run;
}

}  // namespace fisherkit::bench
