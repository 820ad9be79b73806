#include "fisherkit/bench/inversion_study.hpp"

#include "fisherkit/bench/method_runner.hpp"
#include "fisherkit/bench/reference_step.hpp"
#include "fisherkit/bench/step_metrics.hpp"
#include "lambda_max_estimates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace fisherkit::bench {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("inversion study: " + what);
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

MethodMetrics measure(Method method, const MethodRun& run, const ReferenceStep& ref,
                      const FisherSystem& s, const StudySetting& setting) {
  MethodMetrics m;
  m.method = method;
  m.setting = setting.index;
  if (method->iterative()) m.krylov = setting.krylov;
  m.damping = s.damping;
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

template <class T>
void require_distinct(const std::vector<T>& list, const char* name) {
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      require(list[i] != list[j], std::string(name) + " lists " + std::to_string(list[i]) +
                                      " twice (a setting would be compared with itself)");
}

}  // namespace

std::string setting_label(int index) {
  // Appending rather than "s" + …, which GCC 12 warns about wrongly (-Wrestrict).
  std::string label(1, 's');
  label += std::to_string(index);
  return label;
}

void validate(const SettingAxes& a) {
  require(!a.rtol.empty(), "no rtol to compare");
  require(!a.maxit.empty(), "no maxit to compare");
  for (double r : a.rtol) {
    require(
        solvers::KrylovSettings::rtol_range.contains(r),
        "rtol " + std::to_string(r) + " must be " + solvers::KrylovSettings::rtol_range.describe());
  }
  for (int m : a.maxit) {
    require(solvers::KrylovSettings::maxit_range.contains(m),
            "maxit " + std::to_string(m) + " must be " +
                solvers::KrylovSettings::maxit_range.describe());
  }
  for (double d : a.damping)
    require(std::isfinite(d) && d > 0, "damping " + std::to_string(d) + " must be finite and > 0");
  require_distinct(a.rtol, "rtol");
  require_distinct(a.maxit, "maxit");
  require_distinct(a.damping, "damping");
}

std::vector<StudySetting> study_settings(const SettingAxes& a) {
  validate(a);
  const std::vector<double> dampings = a.damping.empty() ? std::vector<double>{kNan} : a.damping;
  std::vector<StudySetting> out;
  for (std::size_t d = 0; d < dampings.size(); ++d) {
    for (std::size_t r = 0; r < a.rtol.size(); ++r) {
      for (std::size_t m = 0; m < a.maxit.size(); ++m) {
        StudySetting s;
        s.index = static_cast<int>(out.size());
        s.krylov = {a.rtol[r], a.maxit[m]};
        s.damping = dampings[d];
        s.damping_index = static_cast<int>(d);
        s.first_of_damping = r == 0 && m == 0;
        out.push_back(s);
      }
    }
  }
  return out;
}

void validate(const StudyOptions& o) {
  validate(o.axes);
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
  /// One per setting, each keeping its methods' objects across updates; the methods that do not
  /// read rtol and maxit always run on the first setting of their damping's runner.
  std::vector<MethodRunner> runners;
  StudyPlan plan;
  Eigen::Index p = -1;  // the network and batch the plan was made for
  Eigen::Index m = -1;
  std::int64_t comparisons = 0;
};

InversionStudy::InversionStudy(StudyOptions options) : options_(std::move(options)) {
  validate(options_);
  settings_ = study_settings(options_.axes);
  state_ = std::make_unique<State>();
  // The methods that do not read rtol and maxit run on the first runner only, so their
  // workspaces and CHOLMOD's symbolic analysis are built once.
  for (const StudySetting& s : settings_) state_->runners.emplace_back(s.krylov);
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
  UpdateReport report;
  report.update = s.update;
  report.episode = static_cast<int>(s.episode);
  // Settings of one damping are consecutive: its reference is computed at its first setting.
  std::optional<ReferenceStep> ref;
  std::optional<FisherSystem> damped;
  std::optional<EigenMetrics> estimates;
  for (const StudySetting& setting : settings_) {
    if (setting.first_of_damping) {
      damped.reset();
      damped.emplace(FisherSystem{s.net, s.theta, s.states, s.grad,
                                  std::isnan(setting.damping) ? s.damping : setting.damping, s.beta,
                                  s.update, s.episode});
      ref = reference_step(*damped, reference);
      // λmax of the undamped F is the same at every damping; the step norm is not.
      if (!estimates) estimates = estimate_lambda_max(*damped, *ref, options_);
      EigenMetrics e = *estimates;
      e.damping = damped->damping;
      e.exact_step_norm = ref->x.norm();
      if (ref->cross_check) {
        e.lambda_max_cross_check = ref->cross_check->lambda_max;
        e.cross_check_step_difference = relative_difference(ref->x, ref->cross_check->x);
      } else {
        e.lambda_max_cross_check = e.cross_check_step_difference = kNan;
      }
      report.eigen.push_back(e);
    }
    for (const MethodPlan& plan : st.plan.methods) {
      if (!plan.runs_at(st.comparisons)) continue;
      if (!plan.method->iterative() && !setting.first_of_damping) continue;
      MethodRunner& runner =
          plan.method->iterative() ? st.runners[setting.index] : st.runners.front();
      const MethodRun run = runner.run(plan.method, *damped);
      report.methods.push_back(measure(plan.method, run, *ref, *damped, setting));
    }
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
