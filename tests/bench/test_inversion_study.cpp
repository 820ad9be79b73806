// The study at one update, on a synthetic CartPole-sized system (4-64-2 tanh, n = 128): what every
// method and estimator must show against the exact eigendecomposition step.
#include "fisherkit/bench/inversion_study.hpp"

#include "fisherkit/bench/reference_step.hpp"
#include "fisherkit/bench/step_metrics.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace fisherkit::bench {
namespace {

struct Synthetic {
  fisher::Mlp net{fisher::MlpSpec{{4, 64, 2}, fisher::Activation::tanh}};
  Eigen::VectorXd theta;
  Eigen::MatrixXd states;
  Eigen::VectorXd grad;

  explicit Synthetic(std::uint64_t seed, int n = 128) {
    std::mt19937_64 rng(seed);
    theta = net.init_params(rng);
    std::normal_distribution<double> normal;
    states.resize(n, 4);
    for (Eigen::Index i = 0; i < states.size(); ++i) states.data()[i] = normal(rng);
    grad.resize(net.num_params());
    for (auto& g : grad) g = 0.01 * normal(rng);
  }
  FisherSystem system(double damping, std::int64_t update = 7) const {
    return {net, theta, states, grad, damping, 1.0, update, 2};
  }
};

const MethodMetrics& row(const UpdateReport& r, Method m) {
  for (const auto& x : r.methods)
    if (x.method == m) return x;
  throw std::logic_error("no row for a method");
}

class InversionStudyAtDamping : public ::testing::TestWithParam<double> {};

TEST_P(InversionStudyAtDamping, ExactMethodsMatchTheReferenceAndKrylovMethodsMeetTheirTolerance) {
  const Synthetic s(11);
  InversionStudy study;
  const UpdateReport r = study.compare(s.system(GetParam()));
  EXPECT_EQ(r.update, 7);
  EXPECT_EQ(r.episode, 2);
  const std::vector<Method> all_methods = study_methods();
  ASSERT_EQ(r.methods.size(), all_methods.size());
  for (std::size_t i = 0; i < all_methods.size(); ++i) {
    const MethodMetrics& m = r.methods[i];
    SCOPED_TRACE(std::string(to_string(m.method)));
    EXPECT_EQ(m.method, all_methods[i]);  // per_update.csv keeps the options' order
    EXPECT_TRUE(solvers::found_solution(m.status)) << solvers::to_string(m.status);
    EXPECT_GT(m.seconds, 0);
    EXPECT_GT(m.step_norm, 0);
    if (m.method->approximate) {
      // K-FAC solves its model of F, not F: a step within 90° of the exact one, nothing iterated.
      EXPECT_EQ(m.status, solvers::Status::approximate);
      EXPECT_EQ(m.iterations, 0);
      EXPECT_GT(m.relative_residual, 1e-6);
      EXPECT_LT(m.angle_to_exact, 1.5);
    } else if (m.method->iterative()) {
      EXPECT_GT(m.iterations, 0);
      EXPECT_GE(m.operator_applications, m.iterations);
      EXPECT_LE(m.iterations, study.options().axes.maxit.front());
      EXPECT_LT(m.relative_residual, 1e-2);
    } else {
      EXPECT_LT(m.angle_to_exact, 1e-6);
      EXPECT_LT(m.relative_residual, 1e-10);
      EXPECT_NEAR(m.step_norm, r.eigen.front().exact_step_norm,
                  1e-10 * r.eigen.front().exact_step_norm);
    }
  }
  // CG's recurred residual test is ‖r‖ ≤ rtol ‖g‖: the true residual is at that level.
  EXPECT_LT(row(r, find("cg")).relative_residual, 10 * study.options().axes.rtol.front());
}

TEST_P(InversionStudyAtDamping, EstimatorsOfLambdaMaxAgainstTheExactValue) {
  const Synthetic s(12);
  InversionStudy study;
  const EigenMetrics e = study.compare(s.system(GetParam())).eigen.front();
  EXPECT_EQ(e.damping, GetParam());
  EXPECT_GT(e.lambda_max_exact, 0);
  EXPECT_NEAR(e.lambda_max_lanczos, e.lambda_max_exact, 1e-6 * e.lambda_max_exact);
  EXPECT_NEAR(e.lambda_max_power, e.lambda_max_exact, 1e-2 * e.lambda_max_exact);
  // The Rayleigh quotient never exceeds λmax.
  EXPECT_LE(e.lambda_max_paper, e.lambda_max_exact * (1 + 1e-12));
  EXPECT_GT(e.power_operator_applications, 0);
  EXPECT_GT(e.lanczos_operator_applications, 0);
  EXPECT_GT(e.paper_operator_applications, 0);
}

INSTANTIATE_TEST_SUITE_P(Damping, InversionStudyAtDamping, ::testing::Values(0.5, 6.0, 60.0));

TEST(InversionStudy, SameSystemGivesTheSameMetricsApartFromTime) {
  const Synthetic s(13);
  InversionStudy a, b;
  const UpdateReport ra = a.compare(s.system(6));
  a.compare(Synthetic(14).system(6));  // state carried between updates must not leak
  const UpdateReport rb = a.compare(s.system(6));
  const UpdateReport rc = b.compare(s.system(6));
  for (const UpdateReport* r : {&rb, &rc}) {
    for (std::size_t i = 0; i < ra.methods.size(); ++i) {
      EXPECT_EQ(ra.methods[i].step_norm, r->methods[i].step_norm);
      EXPECT_EQ(ra.methods[i].angle_to_exact, r->methods[i].angle_to_exact);
      EXPECT_EQ(ra.methods[i].relative_residual, r->methods[i].relative_residual);
      EXPECT_EQ(ra.methods[i].iterations, r->methods[i].iterations);
      EXPECT_EQ(ra.methods[i].operator_applications, r->methods[i].operator_applications);
    }
    EXPECT_EQ(ra.eigen.front().lambda_max_power, r->eigen.front().lambda_max_power);
    EXPECT_EQ(ra.eigen.front().lambda_max_lanczos, r->eigen.front().lambda_max_lanczos);
    EXPECT_EQ(ra.eigen.front().lambda_max_paper, r->eigen.front().lambda_max_paper);
  }
}

TEST(InversionStudy, EstimatorStartsDependOnTheUpdateIndex) {
  const Synthetic s(15);
  InversionStudy study;
  const EigenMetrics e1 = study.compare(s.system(6, 1)).eigen.front();
  const EigenMetrics e2 = study.compare(s.system(6, 2)).eigen.front();
  EXPECT_NE(e1.lambda_max_paper, e2.lambda_max_paper);
}

TEST(InversionStudy, ReferenceStepSolvesTheDampedSystem) {
  const Synthetic s(16);
  const ReferenceStep ref = reference_step(s.system(6));
  EXPECT_LT(relative_residual(ref.fisher, 6, ref.x, s.grad), 1e-13);
  const fisher::FisherOperator op(s.net, s.theta, s.states);
  EXPECT_LT((op.explicit_matrix() - ref.fisher).norm(), 1e-14 * ref.fisher.norm());
  // F has rank at most n·k = 256 < p = 450.
  EXPECT_NEAR(ref.lambda_min, 0, 1e-10 * ref.lambda_max);
}

TEST(InversionStudy, TheGramReferenceIsCrossCheckedByThePxPEigendecomposition) {
  const Synthetic s(18);
  InversionStudy study;
  ASSERT_TRUE(study.plan().methods.empty());  // planned at the first comparison
  const UpdateReport r = study.compare(s.system(6));
  ASSERT_EQ(study.plan().cross_check.every, 1);
  EXPECT_LT(r.eigen.front().cross_check_step_difference, 1e-10);
  EXPECT_LT(std::abs(r.eigen.front().lambda_max_cross_check - r.eigen.front().lambda_max_exact),
            1e-10 * r.eigen.front().lambda_max_exact);
  for (const MethodMetrics& m : r.methods) {
    SCOPED_TRACE(std::string(to_string(m.method)));
    // Both references are exact: each step is as far from one as from the other.
    EXPECT_NEAR(m.angle_to_cross_check, m.angle_to_exact, 1e-9);
    if (m.method->exact) {
      EXPECT_LT(m.angle_to_cross_check, 1e-8);
    }
  }
}

// The CartPole net under a budget that thins CHOLMOD (its factor fits, 3.9 MB) and skips the
// methods on the explicit F and the cross-check (4.9 MB each): rows only where the plan runs them.
TEST(InversionStudy, ThePlanThinsAndSkipsThePxPMethods) {
  const Synthetic s(19);
  StudyOptions options;
  options.dense.every_update_max_params = 100;
  options.dense.every = 3;
  options.dense.memory_bytes = 4.5e6;
  InversionStudy study(options);
  for (int comparison = 0; comparison < 5; ++comparison) {
    const UpdateReport r = study.compare(s.system(6, comparison));
    std::vector<std::string> names;
    for (const MethodMetrics& m : r.methods) names.emplace_back(to_string(m.method));
    const std::vector<std::string> expected =
        comparison % 3 == 0
            ? std::vector<std::string>{"minres-qlp", "cg",      "minres-qlp-jacobi", "cg-jacobi",
                                       "kfac",       "cholmod", "woodbury"}
            : std::vector<std::string>{"minres-qlp", "cg",   "minres-qlp-jacobi",
                                       "cg-jacobi",  "kfac", "woodbury"};
    EXPECT_EQ(names, expected) << "comparison " << comparison;
    EXPECT_TRUE(std::isnan(r.eigen.front().lambda_max_cross_check));
    for (const MethodMetrics& m : r.methods) {
      EXPECT_TRUE(std::isnan(m.angle_to_cross_check));
      // Residuals through the products when the explicit F is not formed.
      if (m.method->exact) {
        EXPECT_LT(m.relative_residual, 1e-10);
        EXPECT_LT(m.angle_to_exact, 1e-8);
      }
    }
  }
  EXPECT_EQ(study.comparisons(), 5);
  EXPECT_TRUE(study.plan().cross_check.skipped());
  for (const MethodPlan& p : study.plan().methods) {
    if (p.method->name == "gauss-jordan" || p.method->name == "cholesky") {
      EXPECT_TRUE(p.skipped());
      EXPECT_NE(p.reason.find("memory budget"), std::string::npos) << p.reason;
    }
  }
}

// The settings as axes: every combination of the lists on the same (F, g), a Krylov method once
// per setting, the methods that do not read rtol and maxit once per damping.
TEST(InversionStudy, SettingsAreTheProductOfTheListsOnTheSameSystem) {
  const Synthetic s(19);
  StudyOptions options;
  options.axes = {{1e-2, 1e-6}, {3, 50}, {6, 60}};
  InversionStudy study(options);
  const std::vector<StudySetting>& settings = study.settings();
  ASSERT_EQ(settings.size(), 8u);
  // Damping outermost, then rtol, then maxit: s0 holds the first of each list.
  EXPECT_EQ(settings[0].krylov.rtol, 1e-2);
  EXPECT_EQ(settings[0].krylov.maxit, 3);
  EXPECT_EQ(settings[0].damping, 6);
  EXPECT_EQ(settings[1].krylov.maxit, 50);
  EXPECT_EQ(settings[2].krylov.rtol, 1e-6);
  EXPECT_EQ(settings[4].damping, 60);
  EXPECT_TRUE(settings[4].first_of_damping);
  EXPECT_FALSE(settings[5].first_of_damping);

  // The system's own d (1.5) is replaced by the listed dampings.
  const UpdateReport r = study.compare(s.system(1.5));
  ASSERT_EQ(r.eigen.size(), 2u);
  EXPECT_EQ(r.eigen[0].damping, 6);
  EXPECT_EQ(r.eigen[1].damping, 60);
  // λmax is the undamped F's: one estimate for both rows. The step shrinks with d.
  EXPECT_EQ(r.eigen[0].lambda_max_exact, r.eigen[1].lambda_max_exact);
  EXPECT_EQ(r.eigen[0].lambda_max_lanczos, r.eigen[1].lambda_max_lanczos);
  EXPECT_GT(r.eigen[0].exact_step_norm, r.eigen[1].exact_step_norm);

  std::size_t iterative = 0, other = 0;
  for (Method m : study_methods()) (m->iterative() ? iterative : other) += 1;
  ASSERT_EQ(r.methods.size(), iterative * settings.size() + other * 2);
  std::map<std::pair<std::string, int>, int> seen;
  for (const MethodMetrics& m : r.methods) {
    const std::string name(to_string(m.method));
    SCOPED_TRACE(name + " s" + std::to_string(m.setting));
    const int times = ++seen[{name, m.setting}];
    EXPECT_EQ(times, 1);
    const StudySetting& setting = settings.at(static_cast<std::size_t>(m.setting));
    EXPECT_EQ(m.damping, setting.damping);
    if (m.method->iterative()) {
      ASSERT_TRUE(m.krylov.has_value());
      EXPECT_EQ(m.krylov->rtol, setting.krylov.rtol);
      EXPECT_EQ(m.krylov->maxit, setting.krylov.maxit);
      EXPECT_LE(m.iterations, setting.krylov.maxit);
    } else {
      // Once per damping, under its first setting, without a tolerance or cap.
      EXPECT_FALSE(m.krylov.has_value());
      EXPECT_TRUE(setting.first_of_damping);
      const double exact = r.eigen[static_cast<std::size_t>(setting.damping_index)].exact_step_norm;
      if (m.method->exact) {
        EXPECT_NEAR(m.step_norm, exact, 1e-10 * exact);
      }
    }
  }
  // Tighter tolerances and larger caps cost more products on the same operator.
  const auto cg = [&](int setting) {
    for (const MethodMetrics& m : r.methods)
      if (m.method == find("cg") && m.setting == setting) return m;
    throw std::logic_error("no cg row");
  };
  EXPECT_LE(cg(0).operator_applications, cg(1).operator_applications);
  EXPECT_LE(cg(1).operator_applications, cg(3).operator_applications);
  EXPECT_LT(cg(3).angle_to_exact, cg(0).angle_to_exact);
  // Setting s0 alone is the single-setting study of the same system at d = 6.
  StudyOptions single;
  single.axes = {{1e-2}, {3}, {6}};
  InversionStudy one(single);
  const UpdateReport r1 = one.compare(s.system(1.5));
  ASSERT_EQ(r1.methods.size(), iterative + other);
  for (const MethodMetrics& m : r1.methods) {
    for (const MethodMetrics& n : r.methods) {
      if (n.method != m.method || n.setting != 0) continue;
      EXPECT_EQ(n.step_norm, m.step_norm) << to_string(m.method);
      EXPECT_EQ(n.iterations, m.iterations) << to_string(m.method);
    }
  }
  EXPECT_EQ(r1.eigen.front().exact_step_norm, r.eigen.front().exact_step_norm);
}

TEST(InversionStudy, BadSettingListsThrowNamingTheList) {
  const auto refused = [](SettingAxes axes, const char* what) {
    try {
      validate(axes);
      ADD_FAILURE() << "accepted " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused({{}, {50}, {}}, "no rtol");
  refused({{1e-4}, {}, {}}, "no maxit");
  refused({{1e-4, 1e-4}, {50}, {}}, "rtol lists");
  refused({{1e-4}, {5, 5}, {}}, "maxit lists");
  refused({{1e-4}, {50}, {6, 6}}, "damping lists");
  refused({{1e-4}, {50}, {6, -1}}, "damping -1");
  refused({{1.5}, {50}, {}}, "rtol 1.5");
  refused({{1e-4}, {0}, {}}, "maxit 0");
  EXPECT_EQ(setting_label(12), "s12");
}

TEST(InversionStudy, MisuseThrowsNamingTheProblem) {
  const Synthetic s(17);
  InversionStudy study;
  EXPECT_THROW(study.compare(s.system(0)), std::invalid_argument);
  EXPECT_THROW(study.compare(s.system(-1)), std::invalid_argument);
  const Eigen::VectorXd short_grad = s.grad.head(10);
  EXPECT_THROW(study.compare({s.net, s.theta, s.states, short_grad, 6, 1, 0, 0}),
               std::invalid_argument);
  StudyOptions bad;
  bad.axes.rtol = {0};
  EXPECT_THROW(InversionStudy{bad}, std::invalid_argument);
  bad = {};
  bad.axes.maxit = {0};
  EXPECT_THROW(InversionStudy{bad}, std::invalid_argument);
  bad = {};
  bad.methods.clear();
  EXPECT_THROW(InversionStudy{bad}, std::invalid_argument);
  bad = {};
  bad.dense.every = 0;
  EXPECT_THROW(InversionStudy{bad}, std::invalid_argument);
  // The plan is made for the first comparison's network and batch.
  study.compare(s.system(6));
  const Synthetic fewer(17, 64);
  EXPECT_THROW(study.compare(fewer.system(6)), std::invalid_argument);
}

}  // namespace
}  // namespace fisherkit::bench
