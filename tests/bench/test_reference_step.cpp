// The Gram reference step (m × m eigendecomposition of J Jᵀ, Woodbury identity) against the p × p
// eigendecomposition of the explicit F: on random low-rank systems, wide and tall, with g in F's
// range (as a TD gradient is) or not, across damping from 1e-3 λmax to 10 λmax; and on real
// Fisher operators of tanh and ReLU networks.
#include "fisherkit/bench/reference_step.hpp"

#include "fisherkit/bench/step_metrics.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/fisher/jacobian.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace fisherkit::bench {
namespace {

Eigen::MatrixXd normal_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(rows, cols);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
  return a;
}

Eigen::MatrixXd explicit_fisher(const Eigen::MatrixXd& jac, double scale) {
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(jac.cols(), jac.cols());
  f.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose(), scale);
  f.triangularView<Eigen::StrictlyUpper>() = f.transpose();
  return f;
}

struct LowRankCase {
  Eigen::Index m, p, rank;
  bool g_in_range;  // g = Jᵀ r, as the TD-loss gradient is
  double damping_over_lambda_max;
};

std::string name(const ::testing::TestParamInfo<LowRankCase>& info) {
  const LowRankCase& c = info.param;
  std::string d = std::to_string(c.damping_over_lambda_max);
  for (char& ch : d)
    if (ch == '.') ch = '_';
  return "m" + std::to_string(c.m) + "_p" + std::to_string(c.p) + "_rank" + std::to_string(c.rank) +
         (c.g_in_range ? "_range_" : "_any_") + "d" + d;
}

class GramReference : public ::testing::TestWithParam<LowRankCase> {};

TEST_P(GramReference, AgreesWithThePxPEigendecompositionTo1e10) {
  const LowRankCase& c = GetParam();
  std::mt19937_64 rng(static_cast<std::uint64_t>(c.m * 1000 + c.p + c.rank));
  const Eigen::MatrixXd jac = normal_matrix(c.m, c.rank, rng) * normal_matrix(c.rank, c.p, rng);
  const double scale = 1.0 / static_cast<double>(c.m);
  const Eigen::MatrixXd f = explicit_fisher(jac, scale);
  const Eigen::VectorXd g = c.g_in_range
                                ? Eigen::VectorXd(jac.transpose() * normal_matrix(c.m, 1, rng))
                                : Eigen::VectorXd(normal_matrix(c.p, 1, rng));

  std::string why;
  const std::optional<CrossCheck> probe = eigen_reference(f, g, 1.0, why);
  ASSERT_TRUE(probe) << why;
  const double damping = c.damping_over_lambda_max * probe->lambda_max;
  const std::optional<CrossCheck> eig = eigen_reference(f, g, damping, why);
  ASSERT_TRUE(eig) << why;

  const ReferenceStep ref = gram_reference(jac, scale, g, damping);
  ASSERT_TRUE(ref.ok()) << ref.message;
  EXPECT_LT(relative_difference(ref.x, eig->x), 1e-10);
  EXPECT_LT(std::abs(ref.lambda_max - eig->lambda_max), 1e-10 * eig->lambda_max);
  EXPECT_LT(relative_residual(f, damping, ref.x, g), 1e-13);

  // F's spectrum: p values, ascending, at least p − rank of them zero (up to rounding).
  ASSERT_EQ(ref.eigenvalues.size(), c.p);
  for (Eigen::Index i = 1; i < c.p; ++i) EXPECT_LE(ref.eigenvalues[i - 1], ref.eigenvalues[i]);
  EXPECT_EQ(ref.lambda_max, ref.eigenvalues[c.p - 1]);
  // Rounding-level values sit near p eps λmax; a random factor's smallest genuine one far above.
  if (c.rank < c.p) {
    EXPECT_LT(std::abs(ref.eigenvalues[c.p - c.rank - 1]), 1e-12 * ref.lambda_max);
  }
  EXPECT_GT(ref.eigenvalues[c.p - c.rank], 1e-10 * ref.lambda_max);
}

// Without refinement the formula loses about log10(λmax / d) digits to cancellation; one step
// takes the step to the level of the p × p reference even at d = 1e-3 λmax.
TEST(GramReferenceRefinement, OneStepRecoversTheDigitsCancellationLoses) {
  std::mt19937_64 rng(5);
  const Eigen::MatrixXd jac = normal_matrix(40, 40, rng) * normal_matrix(40, 120, rng);
  const double scale = 1.0 / 40;
  const Eigen::MatrixXd f = explicit_fisher(jac, scale);
  const Eigen::VectorXd g = jac.transpose() * normal_matrix(40, 1, rng);
  std::string why;
  const double lambda_max = eigen_reference(f, g, 1.0, why)->lambda_max;
  const double damping = 1e-3 * lambda_max;
  const Eigen::VectorXd exact = eigen_reference(f, g, damping, why)->x;
  const double plain =
      relative_residual(f, damping, gram_reference(jac, scale, g, damping, 0).x, g);
  const double refined =
      relative_residual(f, damping, gram_reference(jac, scale, g, damping, 1).x, g);
  EXPECT_LE(refined, plain);
  EXPECT_LT(refined, 1e-14);
  EXPECT_LT(relative_difference(gram_reference(jac, scale, g, damping, 1).x, exact), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(
    LowRank, GramReference,
    ::testing::Values(LowRankCase{30, 80, 30, true, 0.07}, LowRankCase{30, 80, 30, false, 0.07},
                      LowRankCase{30, 80, 12, true, 0.07}, LowRankCase{30, 80, 12, false, 1e-3},
                      LowRankCase{30, 80, 30, true, 1e-3}, LowRankCase{30, 80, 30, true, 10.0},
                      LowRankCase{90, 40, 40, true, 0.07}, LowRankCase{90, 40, 25, false, 0.07},
                      LowRankCase{60, 60, 60, false, 0.5}, LowRankCase{256, 450, 200, true, 0.07}),
    name);

struct NetCase {
  std::vector<int> layers;
  fisher::Activation activation;
  int batch;
  double damping;
};

class GramReferenceOnFisher : public ::testing::TestWithParam<NetCase> {};

// The study's reference_step on a real Fisher operator, with its p × p cross-check, agrees with
// the eigendecomposition of FisherOperator::explicit_matrix (what the study used before).
TEST_P(GramReferenceOnFisher, AgreesWithTheEigendecompositionOfTheExplicitF) {
  const NetCase& c = GetParam();
  const fisher::Mlp net(fisher::MlpSpec{c.layers, c.activation});
  std::mt19937_64 rng(21);
  const Eigen::VectorXd theta = net.init_params(rng);
  const Eigen::MatrixXd states = normal_matrix(c.batch, c.layers.front(), rng);
  const fisher::FisherOperator op(net, theta, states);
  // A TD-like gradient: Jᵀ r / n.
  const Eigen::VectorXd grad =
      op.jacobian().transpose() * normal_matrix(op.jacobian_rows(), 1, rng) / c.batch;
  const FisherSystem system{net, theta, states, grad, c.damping, 1.0, 0, 0};

  const ReferenceStep ref = reference_step(system);
  ASSERT_TRUE(ref.ok()) << ref.message;
  ASSERT_TRUE(ref.cross_check.has_value()) << ref.message;
  const Eigen::MatrixXd f = op.explicit_matrix();
  EXPECT_EQ(ref.fisher, f);  // the same F, bit for bit
  std::string why;
  const std::optional<CrossCheck> eig = eigen_reference(f, grad, c.damping, why);
  ASSERT_TRUE(eig) << why;
  EXPECT_EQ(ref.cross_check->x, eig->x);
  EXPECT_LT(relative_difference(ref.x, eig->x), 1e-10);
  EXPECT_LT(std::abs(ref.lambda_max - eig->lambda_max), 1e-10 * eig->lambda_max);
  EXPECT_LT(study_residual(system, ref, ref.x), 1e-13);

  // Without the cross-check: no explicit F, the same step, residuals through products.
  ReferenceOptions none;
  none.cross_check_max_params = 0;
  const ReferenceStep bare = reference_step(system, none);
  EXPECT_FALSE(bare.cross_check.has_value());
  EXPECT_EQ(bare.fisher.size(), 0);
  EXPECT_EQ(bare.x, ref.x);
  EXPECT_LT(study_residual(system, bare, bare.x), 1e-13);
  EXPECT_NEAR(study_residual(system, bare, eig->x), study_residual(system, ref, eig->x), 1e-14);
}

INSTANTIATE_TEST_SUITE_P(Networks, GramReferenceOnFisher,
                         ::testing::Values(NetCase{{4, 64, 2}, fisher::Activation::tanh, 128, 6},
                                           NetCase{{4, 64, 2}, fisher::Activation::tanh, 128, 0.1},
                                           NetCase{{8, 32, 16, 4}, fisher::Activation::relu, 64, 6},
                                           NetCase{
                                               {6, 24, 24, 3}, fisher::Activation::tanh, 200, 6}));

TEST(GramReference, FailsAsAStatusOnNonFiniteInput) {
  std::mt19937_64 rng(3);
  Eigen::MatrixXd jac = normal_matrix(5, 9, rng);
  Eigen::VectorXd g = normal_matrix(9, 1, rng);
  g[4] = std::nan("");
  ReferenceStep r = gram_reference(jac, 0.2, g, 1.0);
  EXPECT_EQ(r.status, solvers::Status::non_finite);
  EXPECT_FALSE(r.x.allFinite());
  EXPECT_TRUE(std::isnan(r.lambda_max));
  g[4] = 1;
  jac(2, 3) = INFINITY;
  r = gram_reference(jac, 0.2, g, 1.0);
  EXPECT_EQ(r.status, solvers::Status::non_finite);
  EXPECT_NE(r.message.find("J"), std::string::npos);
}

TEST(GramReference, MisuseThrows) {
  std::mt19937_64 rng(4);
  const Eigen::MatrixXd jac = normal_matrix(5, 9, rng);
  const Eigen::VectorXd g = normal_matrix(9, 1, rng);
  EXPECT_THROW(gram_reference(jac, 0.2, g.head(8), 1.0), std::invalid_argument);
  EXPECT_THROW(gram_reference(jac, 0.2, g, 0.0), std::invalid_argument);
  EXPECT_THROW(gram_reference(jac, 0.0, g, 1.0), std::invalid_argument);
  EXPECT_THROW(gram_reference(jac, 0.2, g, 1.0, -1), std::invalid_argument);
  ReferenceOptions bad;
  bad.cross_check_max_params = -1;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

TEST(RelativeDifference, IsNanWithoutAMeaningfulScale) {
  const Eigen::VectorXd a = Eigen::VectorXd::Ones(3);
  EXPECT_DOUBLE_EQ(relative_difference(2 * a, a), 1.0);
  EXPECT_TRUE(std::isnan(relative_difference(a, Eigen::VectorXd::Zero(3))));
  EXPECT_THROW(relative_difference(a, Eigen::VectorXd::Ones(2)), std::invalid_argument);
}

}  // namespace
}  // namespace fisherkit::bench
