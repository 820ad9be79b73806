// The Fisher operator: matrix-free F v against the explicit F, the explicit J against JVPs, the
// layer-wise Gram against J Jᵀ, and the LowRankFactor adapter.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/jacobian.hpp"

#include "network_cases.hpp"

#include <gtest/gtest.h>

#include <type_traits>
#include <utility>
#include <vector>

namespace fisherkit::fisher {
namespace {

using testing::NetworkCase;
using testing::random_matrix;
using testing::random_params;
using testing::random_vector;
using testing::relative_error;

class FisherOperatorTest : public ::testing::TestWithParam<NetworkCase> {
 protected:
  void SetUp() override {
    net_ = std::make_unique<Mlp>(MlpSpec{GetParam().layers, GetParam().activation});
    std::mt19937_64 rng(99);
    theta_ = random_params(*net_, rng);
    states_ = random_matrix(6, net_->inputs(), rng);
    v_ = random_vector(net_->num_params(), rng);
  }
  std::unique_ptr<Mlp> net_;
  Vector theta_, v_;
  Matrix states_;
};

TEST_P(FisherOperatorTest, JacobianRowsAreSampleMajorThenOutput) {
  const FisherOperator f(*net_, theta_, states_);
  const Matrix j = f.jacobian();
  ASSERT_EQ(j.rows(), states_.rows() * net_->outputs());
  ASSERT_EQ(j.cols(), net_->num_params());
  MlpWorkspace ws;
  net_->forward(theta_, states_, ws);
  Matrix jv;
  net_->jvp(theta_, v_, ws, jv);
  const Vector jv_flat = j * v_;
  for (Eigen::Index i = 0; i < states_.rows(); ++i)
    for (Eigen::Index a = 0; a < net_->outputs(); ++a)
      EXPECT_NEAR(jv_flat[i * net_->outputs() + a], jv(i, a), 1e-12 * (1 + jv.norm()));
}

TEST_P(FisherOperatorTest, MatrixFreeProductEqualsExplicitFisher) {
  for (double beta : {1.0, 0.7}) {
    const FisherOperator f(*net_, theta_, states_, beta);
    const Matrix explicit_f = f.explicit_matrix();
    Vector y(f.size());
    f.apply(v_, y);
    EXPECT_LE(relative_error(y, explicit_f * v_), 1e-12) << "beta " << beta;
    const Matrix j = f.jacobian();
    const Matrix by_definition = beta * beta / states_.rows() * j.transpose() * j;
    EXPECT_LE(relative_error(explicit_f, by_definition), 1e-12);
  }
}

TEST_P(FisherOperatorTest, LayerwiseGramEqualsJacobianGram) {
  const FisherOperator f(*net_, theta_, states_);
  const Matrix j = f.jacobian();
  Matrix g;
  f.gram(g);
  const Matrix expected = j * j.transpose();
  EXPECT_LE(relative_error(g, expected), 1e-12);
  EXPECT_EQ(g, g.transpose());
}

// Batches large enough for the packed triangular products to block (m = 300 rows, several
// panels), a network without hidden layer, and one workspace reused across sizes: each Gram is
// J Jᵀ whatever the previous call left behind.
TEST(LayerwiseGram, EqualsJacobianGramAtBlockedSizesWithoutHiddenLayersAndOnAReusedWorkspace) {
  std::mt19937_64 rng(5);
  MlpWorkspace ws;
  Matrix g;
  for (const auto& [layers, n] : std::vector<std::pair<std::vector<int>, int>>{
           {{5, 40, 30, 3}, 100}, {{3, 2}, 37}, {{4, 9, 2}, 11}, {{5, 40, 30, 3}, 64}}) {
    const Mlp net({layers, Activation::tanh});
    const Vector theta = random_params(net, rng);
    const Matrix states = random_matrix(n, net.inputs(), rng);
    net.forward(theta, states, ws);
    Matrix j;
    output_jacobian(net, theta, ws, j);
    jacobian_gram(net, theta, ws, g);
    const Matrix expected = j * j.transpose();
    EXPECT_LE(relative_error(g, expected), 1e-12)
        << "network of " << layers.size() << " sizes, n = " << n;
    EXPECT_EQ(g, g.transpose());
  }
}

TEST_P(FisherOperatorTest, FactorIsJacobianWithoutFormingIt) {
  const FisherOperator f(*net_, theta_, states_, 1.5);
  const FisherFactor factor = f.factor();
  const Matrix j = f.jacobian();
  ASSERT_EQ(factor.rows(), j.rows());
  ASSERT_EQ(factor.cols(), j.cols());
  EXPECT_DOUBLE_EQ(factor.scale(), 1.5 * 1.5 / states_.rows());
  Vector u(factor.rows());
  factor.multiply(v_, u);
  EXPECT_LE(relative_error(u, j * v_), 1e-12);
  std::mt19937_64 rng(5);
  const Vector w = random_vector(factor.rows(), rng);
  Vector jtw(factor.cols());
  factor.multiply_transpose(w, jtw);
  EXPECT_LE(relative_error(jtw, j.transpose() * w), 1e-12);
  Matrix g;
  factor.gram(g);
  EXPECT_LE(relative_error(g, j * j.transpose()), 1e-12);
  // s Jᵀ(J v) through the factor is F v.
  Vector fv(f.size());
  f.apply(v_, fv);
  factor.multiply_transpose(u, jtw);
  EXPECT_LE(relative_error(factor.scale() * jtw, fv), 1e-12);
}

TEST_P(FisherOperatorTest, RefreshFollowsThetaChangedInPlace) {
  Vector theta = theta_;
  FisherOperator f(*net_, theta, states_);
  theta *= 1.3;
  f.refresh();
  const FisherOperator fresh(*net_, theta, states_);
  Vector a(f.size()), b(f.size());
  f.apply(v_, a);
  fresh.apply(v_, b);
  EXPECT_EQ(a, b);
}

// On a borrowed forward pass (the TD loss's, in the agent) the operator runs none of its own and
// every product is the one of the operator that ran its own, bit for bit.
TEST_P(FisherOperatorTest, OnABorrowedForwardPassEveryProductIsTheSameBitForBit) {
  for (double beta : {1.0, 0.7}) {
    const FisherOperator own(*net_, theta_, states_, beta);
    MlpWorkspace ws;
    net_->forward(theta_, states_, ws);
    const Matrix q = ws.output();
    const FisherOperator borrowed(*net_, theta_, ws, beta);
    EXPECT_EQ(&borrowed.states(), &states_);
    EXPECT_EQ(borrowed.batch_size(), own.batch_size());
    EXPECT_EQ(borrowed.scale(), own.scale());
    Vector a(own.size()), b(own.size());
    own.apply(v_, a);
    borrowed.apply(v_, b);
    EXPECT_EQ(a, b) << "beta " << beta;
    EXPECT_EQ(own.jacobian(), borrowed.jacobian());
    EXPECT_EQ(own.explicit_matrix(), borrowed.explicit_matrix());
    Matrix ga, gb;
    own.gram(ga);
    borrowed.gram(gb);
    EXPECT_EQ(ga, gb);
    Vector ua(own.jacobian_rows()), ub(own.jacobian_rows());
    own.jacobian_times(v_, ua);
    borrowed.jacobian_times(v_, ub);
    EXPECT_EQ(ua, ub);
    own.jacobian_transpose_times(ua, a);
    borrowed.jacobian_transpose_times(ua, b);
    EXPECT_EQ(a, b);
    // The products wrote their scratch space into ws, never its forward pass.
    EXPECT_EQ(ws.output(), q);
    borrowed.apply(v_, b);
    own.apply(v_, a);
    EXPECT_EQ(a, b);
  }
}

TEST_P(FisherOperatorTest, OnABorrowedForwardPassRefreshAndANewForwardPassMoveIt) {
  Vector theta = theta_;
  MlpWorkspace ws;
  net_->forward(theta, states_, ws);
  FisherOperator borrowed(*net_, theta, ws);
  theta *= 1.3;
  borrowed.refresh();
  const FisherOperator fresh(*net_, theta, states_);
  Vector a(fresh.size()), b(fresh.size());
  fresh.apply(v_, a);
  borrowed.apply(v_, b);
  EXPECT_EQ(a, b);
  // A forward pass into the workspace by someone else (the agent's TD loss at the next update).
  theta *= 0.5;
  const Matrix other = 2.0 * states_;
  net_->forward(theta, other, ws);
  const FisherOperator fresh_other(*net_, theta, other);
  EXPECT_EQ(&borrowed.states(), &other);
  fresh_other.apply(v_, a);
  borrowed.apply(v_, b);
  EXPECT_EQ(a, b);
}

INSTANTIATE_TEST_SUITE_P(Networks, FisherOperatorTest,
                         ::testing::ValuesIn(testing::network_cases()),
                         [](const auto& info) { return testing::case_name(info.param); });

TEST(FisherOperatorErrors, RejectsBadBetaAndSizes) {
  const Mlp net({{2, 3, 2}, Activation::tanh});
  const Vector theta = Vector::Zero(net.num_params());
  const Matrix s = Matrix::Ones(4, 2);
  EXPECT_THROW(FisherOperator(net, theta, s, 0.0), std::invalid_argument);
  const Matrix wrong = Matrix::Ones(4, 3);
  EXPECT_THROW(FisherOperator(net, theta, wrong), std::invalid_argument);
  const FisherOperator f(net, theta, s);
  Vector y(3);
  EXPECT_THROW(f.apply(theta, y), std::invalid_argument);
  Vector u(5);
  EXPECT_THROW(f.jacobian_times(theta, u), std::invalid_argument);
  MlpWorkspace empty;
  EXPECT_THROW(FisherOperator(net, theta, empty), std::invalid_argument);
  MlpWorkspace ws;
  net.forward(theta, s, ws);
  EXPECT_THROW(FisherOperator(net, theta, ws, 0.0), std::invalid_argument);
  const Vector short_theta = Vector::Zero(net.num_params() - 1);
  EXPECT_THROW(FisherOperator(net, short_theta, ws), std::invalid_argument);
  const Mlp other({{2, 3, 3}, Activation::tanh});
  const Vector other_theta = Vector::Zero(other.num_params());
  EXPECT_THROW(FisherOperator(other, other_theta, ws), std::invalid_argument);
}

// θ, S and a borrowed forward pass are kept by reference: temporaries do not compile.
static_assert(std::is_constructible_v<FisherOperator, const Mlp&, const Vector&, const Matrix&>);
static_assert(!std::is_constructible_v<FisherOperator, const Mlp&, Vector, const Matrix&>);
static_assert(!std::is_constructible_v<FisherOperator, const Mlp&, const Vector&, Matrix>);
static_assert(!std::is_constructible_v<FisherOperator, const Mlp&, const Vector&, Matrix, double>);
static_assert(std::is_constructible_v<FisherOperator, const Mlp&, const Vector&, MlpWorkspace&>);
static_assert(!std::is_constructible_v<FisherOperator, const Mlp&, Vector, MlpWorkspace&>);
static_assert(!std::is_constructible_v<FisherOperator, const Mlp&, const Vector&, MlpWorkspace>);
static_assert(
    !std::is_constructible_v<FisherOperator, const Mlp&, const Vector&, const MlpWorkspace&>);

}  // namespace
}  // namespace fisherkit::fisher
