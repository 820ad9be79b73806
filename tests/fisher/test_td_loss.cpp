// The TD loss L = (1/n) Σ (Q(s_j, a_j) − y_j)² and its gradient, through the taken actions only;
// the residuals; the general form with a per-residual loss.

#include "fisherkit/fisher/td_loss.hpp"

#include "network_cases.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <utility>

namespace fisherkit::fisher {
namespace {

using testing::NetworkCase;
using testing::random_matrix;
using testing::random_params;
using testing::random_vector;
using testing::relative_error;

class TdLossTest : public ::testing::TestWithParam<NetworkCase> {
 protected:
  void SetUp() override {
    net_ = std::make_unique<Mlp>(MlpSpec{GetParam().layers, GetParam().activation});
    std::mt19937_64 rng(31);
    theta_ = random_params(*net_, rng);
    states_ = random_matrix(9, net_->inputs(), rng);
    targets_ = random_vector(9, rng);
    actions_.resize(9);
    std::uniform_int_distribution<int> pick(0, net_->outputs() - 1);
    for (int j = 0; j < 9; ++j) actions_[j] = pick(rng);
  }
  std::unique_ptr<Mlp> net_;
  Vector theta_, targets_;
  Matrix states_;
  Eigen::VectorXi actions_;
  TdLossWorkspace ws_;
};

TEST_P(TdLossTest, LossIsTheMeanSquaredTdErrorOfTheTakenActions) {
  const Matrix q = (*net_)(theta_, states_);
  double expected = 0.0;
  for (int j = 0; j < 9; ++j) expected += std::pow(q(j, actions_[j]) - targets_[j], 2);
  expected /= 9.0;
  EXPECT_NEAR(td_loss(*net_, theta_, states_, actions_, targets_, ws_), expected, 1e-14);
  Vector g(net_->num_params());
  EXPECT_NEAR(td_loss_and_gradient(*net_, theta_, states_, actions_, targets_, g, ws_), expected,
              1e-14);
}

TEST_P(TdLossTest, GradientMatchesCentralDifferences) {
  Vector g(net_->num_params());
  td_loss_and_gradient(*net_, theta_, states_, actions_, targets_, g, ws_);
  const double h = 1e-6;
  Vector fd(g.size());
  for (Eigen::Index c = 0; c < g.size(); ++c) {
    Vector tp = theta_, tm = theta_;
    tp[c] += h;
    tm[c] -= h;
    fd[c] = (td_loss(*net_, tp, states_, actions_, targets_, ws_) -
             td_loss(*net_, tm, states_, actions_, targets_, ws_)) /
            (2 * h);
  }
  EXPECT_LE(relative_error(g, fd), 1e-6);
}

TEST_P(TdLossTest, OtherActionsDoNotEnterTheGradient) {
  // Changing what the untaken outputs would need (nothing) leaves g as (2/n) Σ r_j ∂Q_{a_j}/∂θ.
  Vector g(net_->num_params());
  td_loss_and_gradient(*net_, theta_, states_, actions_, targets_, g, ws_);
  const Matrix q = (*net_)(theta_, states_);
  Matrix u = Matrix::Zero(9, net_->outputs());
  for (int j = 0; j < 9; ++j) u(j, actions_[j]) = 2.0 / 9.0 * (q(j, actions_[j]) - targets_[j]);
  MlpWorkspace ws;
  net_->forward(theta_, states_, ws);
  Vector expected(net_->num_params());
  net_->vjp(theta_, u, ws, expected);
  EXPECT_LE(relative_error(g, expected), 1e-14);
}

TEST_P(TdLossTest, ResidualsAreQOfTheTakenActionMinusTheTarget) {
  const Matrix q = (*net_)(theta_, states_);
  const Vector& r = td_residuals(*net_, theta_, states_, actions_, targets_, ws_);
  ASSERT_EQ(r.size(), 9);
  for (int j = 0; j < 9; ++j) EXPECT_EQ(r[j], q(j, actions_[j]) - targets_[j]);
  EXPECT_EQ(&ws_.net.layer_input(0), &states_);  // ws.net holds the forward pass at (θ, S)
  EXPECT_EQ(ws_.net.output(), q);
}

// A per-residual loss for the general form: ℓ(r) = r⁴ / 4, ℓ'(r) = r³.
struct Quartic {
  double value(double r) const { return r * r * r * r / 4; }
  double derivative(double r) const { return r * r * r; }
};
static_assert(ResidualLoss<Quartic>);
static_assert(!ResidualLoss<double>);

// The general form is (1/n) Σ ℓ(r_j) with output weights ℓ'(r_j) / n, summed in sample order.
TEST_P(TdLossTest, GeneralFormIsTheMeanOfThePerResidualLossWithItsGradient) {
  const Matrix q = (*net_)(theta_, states_);
  double expected = 0.0;
  Matrix u = Matrix::Zero(9, net_->outputs());
  for (int j = 0; j < 9; ++j) {
    const double r = q(j, actions_[j]) - targets_[j];
    expected += Quartic{}.value(r);
    u(j, actions_[j]) = Quartic{}.derivative(r) / 9.0;
  }
  expected /= 9.0;
  Vector g(net_->num_params());
  EXPECT_EQ(td_loss_and_gradient(*net_, theta_, states_, actions_, targets_, Quartic{}, g, ws_),
            expected);
  MlpWorkspace ws;
  net_->forward(theta_, states_, ws);
  Vector by_hand(net_->num_params());
  net_->vjp(theta_, u, ws, by_hand);
  EXPECT_EQ(g, by_hand);
  // Against central differences of the loss it reports.
  const double h = 1e-6;
  Vector fd(g.size()), scratch(g.size());
  for (Eigen::Index c = 0; c < g.size(); ++c) {
    Vector tp = theta_, tm = theta_;
    tp[c] += h;
    tm[c] -= h;
    fd[c] =
        (td_loss_and_gradient(*net_, tp, states_, actions_, targets_, Quartic{}, scratch, ws_) -
         td_loss_and_gradient(*net_, tm, states_, actions_, targets_, Quartic{}, scratch, ws_)) /
        (2 * h);
  }
  EXPECT_LE(relative_error(g, fd), 1e-6);
}

// With ℓ(r) = r² the general form is the squared TD loss (to rounding: its weights are 2r / n,
// the squared form's r · (2 / n)).
TEST_P(TdLossTest, GeneralFormWithTheSquareIsTheTdLoss) {
  struct Square {
    double value(double r) const { return r * r; }
    double derivative(double r) const { return 2.0 * r; }
  };
  Vector g(net_->num_params()), g_sq(net_->num_params());
  const double l =
      td_loss_and_gradient(*net_, theta_, states_, actions_, targets_, Square{}, g, ws_);
  const double l_sq = td_loss_and_gradient(*net_, theta_, states_, actions_, targets_, g_sq, ws_);
  EXPECT_EQ(l, l_sq);
  EXPECT_LE(relative_error(g, g_sq), 1e-14);
}

INSTANTIATE_TEST_SUITE_P(Networks, TdLossTest, ::testing::ValuesIn(testing::network_cases()),
                         [](const auto& info) { return testing::case_name(info.param); });

TEST(TdLossErrors, ShapesActionsAndTargetsAreValidated) {
  const Mlp net({{2, 3, 2}, Activation::tanh});
  const Vector theta = Vector::Zero(net.num_params());
  const Matrix s = Matrix::Ones(3, 2);
  Eigen::VectorXi actions(3);
  actions << 0, 1, 1;
  const Vector y = Vector::Zero(3);
  TdLossWorkspace ws;
  EXPECT_NO_THROW(td_loss(net, theta, s, actions, y, ws));
  EXPECT_THROW(td_loss(net, theta, s, actions.head(2), y, ws), std::invalid_argument);
  EXPECT_THROW(td_loss(net, theta, s, actions, y.head(2), ws), std::invalid_argument);
  Eigen::VectorXi bad = actions;
  bad[2] = 2;
  EXPECT_THROW(td_loss(net, theta, s, bad, y, ws), std::invalid_argument);
  bad[2] = -1;
  EXPECT_THROW(td_loss(net, theta, s, bad, y, ws), std::invalid_argument);
  Vector nan_y = y;
  nan_y[1] = std::nan("");
  EXPECT_THROW(td_loss(net, theta, s, actions, nan_y, ws), std::invalid_argument);
  Vector g(net.num_params() + 1);
  EXPECT_THROW(td_loss_and_gradient(net, theta, s, actions, y, g, ws), std::invalid_argument);
  EXPECT_THROW(td_residuals(net, theta, s, bad, y, ws), std::invalid_argument);
  EXPECT_THROW(td_residuals(net, theta, s, actions, nan_y, ws), std::invalid_argument);
}

// ws.net keeps a pointer to the states (as Mlp::forward): temporaries do not compile.
template <class States>
concept TdLossTakes = requires(const Mlp& net, const Vector& theta, States&& states,
                               const Eigen::VectorXi& actions, const Vector& y, Vector& g,
                               TdLossWorkspace& ws) {
  td_loss(net, theta, std::forward<States>(states), actions, y, ws);
};
template <class States>
concept TdGradientTakes = requires(const Mlp& net, const Vector& theta, States&& states,
                                   const Eigen::VectorXi& actions, const Vector& y, Vector& g,
                                   TdLossWorkspace& ws) {
  td_loss_and_gradient(net, theta, std::forward<States>(states), actions, y, g, ws);
  td_residuals(net, theta, std::forward<States>(states), actions, y, ws);
};
template <class States>
concept TdGeneralTakes = requires(const Mlp& net, const Vector& theta, States&& states,
                                  const Eigen::VectorXi& actions, const Vector& y, Vector& g,
                                  TdLossWorkspace& ws) {
  td_loss_and_gradient(net, theta, std::forward<States>(states), actions, y, Quartic{}, g, ws);
};
static_assert(TdLossTakes<const Matrix&> && TdGradientTakes<const Matrix&> &&
              TdGeneralTakes<const Matrix&>);
static_assert(!TdLossTakes<Matrix> && !TdGradientTakes<Matrix> && !TdGeneralTakes<Matrix>);

}  // namespace
}  // namespace fisherkit::fisher
