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

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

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
    m.step_norm = m.angle_to_exact = m.relative_residual = m.angle_to_cross_check = kNan;
    return m;
  }
  m.step_norm = x.norm();
  // A failed reference is NaN throughout, and so is every angle to it.
  m.angle_to_exact = angle_between(ref.x, x);
  m.relative_residual = study_residual(s, ref, x);
  m.angle_to_cross_check = ref.cross_check ? angle_between(ref.cross_check->x, x) : kNan;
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
  try {
    validate(o.reference);
    validate(o.dense);
  } catch (const std::invalid_argument& e) {
    require(false, e.what());
  }
}

StudyPlan plan_study(const StudyOptions& o, Eigen::Index p, Eigen::Index m) {
  StudyPlan plan;
  plan.methods = plan_methods(o.methods, p, m, o.dense);
  plan.cross_check = plan_cross_check(p, o.reference.cross_check_max_params, o.dense);
  return plan;
}

struct InversionStudy::State {
  MethodRunner runner;
  StudyPlan plan;
  Eigen::Index p = -1;  // the network and batch the plan was made for
  Eigen::Index m = -1;
  std::int64_t comparisons = 0;
};

InversionStudy::InversionStudy(StudyOptions options) : options_(std::move(options)) {
  validate(options_);
  state_ = std::make_unique<State>(State{MethodRunner(options_.krylov), {}});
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

  State& st = *state_;
  const Eigen::Index m = s.states.rows() * s.net.outputs();
  if (st.p < 0) {
    st.plan = plan_study(options_, p, m);
    st.p = p;
    st.m = m;
  }
  // The plan (and its budget) was made for one network and batch size.
  require(p == st.p && m == st.m, "the system has p = " + std::to_string(p) +
                                      " and m = " + std::to_string(m) +
                                      ", the study's first had p = " + std::to_string(st.p) +
                                      " and m = " + std::to_string(st.m));

  ReferenceOptions reference = options_.reference;
  if (!st.plan.cross_check.runs_at(st.comparisons)) reference.cross_check_max_params = 0;
  const ReferenceStep ref = reference_step(s, reference);
  UpdateReport report;
  report.update = s.update;
  report.episode = static_cast<int>(s.episode);
  for (const MethodPlan& plan : st.plan.methods) {
    if (!plan.runs_at(st.comparisons)) continue;
    const MethodRun run = st.runner.run(plan.method, s);
    report.methods.push_back(measure(plan.method, run, ref, s));
  }
  report.eigen = estimate_lambda_max(s, ref, options_);
  if (ref.cross_check) {
    report.eigen.lambda_max_cross_check = ref.cross_check->lambda_max;
    report.eigen.cross_check_step_difference = relative_difference(ref.x, ref.cross_check->x);
  } else {
    report.eigen.lambda_max_cross_check = report.eigen.cross_check_step_difference = kNan;
  }
  ++st.comparisons;
  return report;
}

const StudyPlan& InversionStudy::plan() const {
  return state_->plan;
}

std::int64_t InversionStudy::comparisons() const {
  return state_->comparisons;
}

}  // namespace fisherkit::bench
