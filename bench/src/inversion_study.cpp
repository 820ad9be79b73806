#include "fisherkit/bench/inversion_study.hpp"

#include "fisherkit/bench/method_runner.hpp"
#include "fisherkit/bench/reference_step.hpp"
#include "fisherkit/bench/step_metrics.hpp"
#include "lambda_max_estimates.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::bench {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("inversion study: " + what);
}

MethodMetrics measure(Method method, const MethodRun& run, const ReferenceStep& ref,
                      const FisherSystem& s) {
  MethodMetrics m;
  m.method = method;
  m.status = run.result.status;
  m.iterations = run.result.stats.iterations;
  m.operator_applications = run.result.stats.operator_applications;
  m.seconds = run.seconds;
  const Eigen::VectorXd& x = run.result.x;
  if (x.size() != ref.x.size() || !x.allFinite()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.step_norm = m.angle_to_exact = m.relative_residual = nan;
    return m;
  }
  m.step_norm = x.norm();
  m.angle_to_exact = angle_between(ref.x, x);
  m.relative_residual = relative_residual(ref.fisher, s.damping, x, s.grad);
  return m;
}

}  // namespace

void validate(const StudyOptions& o) {
  try {
    solvers::validate(o.krylov);
  } catch (const std::invalid_argument& e) {
    require(false, e.what());
  }
  require(std::isfinite(o.power_tolerance) && o.power_tolerance > 0, "power_tolerance must be > 0");
  require(o.power_maxit >= 1, "power_maxit must be >= 1");
  require(std::isfinite(o.lanczos_tolerance) && o.lanczos_tolerance > 0,
          "lanczos_tolerance must be > 0");
  require(o.lanczos_maxit >= 1, "lanczos_maxit must be >= 1");
  require(std::isfinite(o.paper_learning_rate) && o.paper_learning_rate > 0,
          "paper_learning_rate must be > 0");
  require(o.paper_max_steps >= 1, "paper_max_steps must be >= 1");
  require(std::isfinite(o.paper_stop) && o.paper_stop > 0, "paper_stop must be > 0");
  require(!o.methods.empty(), "no methods to compare");
  for (Method m : o.methods) require(m != nullptr, "a method is not set");
}

struct InversionStudy::State {
  MethodRunner runner;
};

InversionStudy::InversionStudy(StudyOptions options) : options_(std::move(options)) {
  validate(options_);
  state_ = std::make_unique<State>(State{MethodRunner(options_.krylov)});
}
InversionStudy::~InversionStudy() = default;
InversionStudy::InversionStudy(InversionStudy&&) noexcept = default;
InversionStudy& InversionStudy::operator=(InversionStudy&&) noexcept = default;

UpdateReport InversionStudy::compare(const FisherSystem& s) {
  const Eigen::Index p = s.net.num_params();
  require(s.theta.size() == p, "theta has " + std::to_string(s.theta.size()) +
                                   " entries, the network " + std::to_string(p) + " parameters");
  require(s.grad.size() == p,
          "g has " + std::to_string(s.grad.size()) + " entries, expected " + std::to_string(p));
  require(s.states.cols() == s.net.inputs() && s.states.rows() > 0,
          "the states are " + std::to_string(s.states.rows()) + " x " +
              std::to_string(s.states.cols()) + ", expected n x " + std::to_string(s.net.inputs()));
  require(std::isfinite(s.damping) && s.damping > 0,
          "damping must be finite and > 0, got " + std::to_string(s.damping));

  const ReferenceStep ref = reference_step(s);
  UpdateReport report;
  report.update = s.update;
  report.episode = static_cast<int>(s.episode);
  for (Method method : options_.methods) {
    const MethodRun run = state_->runner.run(method, s);
    report.methods.push_back(measure(method, run, ref, s));
  }
  report.eigen = estimate_lambda_max(s, ref, options_);
  return report;
}

}  // namespace fisherkit::bench
