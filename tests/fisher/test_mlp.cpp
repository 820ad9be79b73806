// The MLP: θ layout, initialisation, forward pass, and its JVP and VJP against finite differences.

#include "fisherkit/fisher/mlp.hpp"

#include "network_cases.hpp"

#include <fisherkit/random/portable.hpp>
#include <fisherkit/solvers/eigenvalue_estimate.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace fisherkit::fisher {
namespace {

using testing::NetworkCase;
using testing::random_matrix;
using testing::random_params;
using testing::random_vector;
using testing::relative_error;

// A 2-2-1 network whose output is written out by hand from the documented θ layout:
// θ = [W0(0,0) W0(0,1) W0(1,0) W0(1,1) b0(0) b0(1) W1(0,0) W1(0,1) b1(0)].
double hand_output(const Vector& t, double x0, double x1, Activation act) {
  const auto sigma = [act](double z) {
    return act == Activation::tanh ? std::tanh(z) : std::max(z, 0.0);
  };
  const double h0 = sigma(t[0] * x0 + t[1] * x1 + t[4]);
  const double h1 = sigma(t[2] * x0 + t[3] * x1 + t[5]);
  return t[6] * h0 + t[7] * h1 + t[8];
}

TEST(MlpLayout, TinyNetworkMatchesTheHandComputedOutput) {
  for (Activation act : {Activation::tanh, Activation::relu}) {
    const Mlp net({{2, 2, 1}, act});
    ASSERT_EQ(net.num_params(), 9);
    EXPECT_EQ(net.weight_offset(0), 0);
    EXPECT_EQ(net.bias_offset(0), 4);
    EXPECT_EQ(net.weight_offset(1), 6);
    EXPECT_EQ(net.bias_offset(1), 8);
    Vector theta(9);
    theta << 0.5, -1.25, 0.75, 0.3, 0.1, -0.2, 1.5, -0.8, 0.05;
    Matrix s(3, 2);
    s << 0.4, -0.7, -1.1, 0.2, 0.9, 1.3;
    const Matrix q = net(theta, s);
    ASSERT_EQ(q.rows(), 3);
    ASSERT_EQ(q.cols(), 1);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(q(i, 0), hand_output(theta, s(i, 0), s(i, 1), act), 1e-15) << to_string(act);
  }
}

TEST(MlpLayout, WeightsAreRowMajorOutputsByInputsThenBias) {
  const Mlp net({{3, 2, 4}, Activation::tanh});
  EXPECT_EQ(net.num_params(), 3 * 2 + 2 + 2 * 4 + 4);
  Vector theta = Vector::LinSpaced(net.num_params(), 0, double(net.num_params() - 1));
  const auto w1 = net.weights(theta, 1);
  ASSERT_EQ(w1.rows(), 4);
  ASSERT_EQ(w1.cols(), 2);
  EXPECT_EQ(w1(0, 1), 9.0);  // offset 8, row 0, column 1
  EXPECT_EQ(w1(3, 0), 14.0);
  EXPECT_EQ(net.bias(theta, 1)(0), 16.0);
  EXPECT_EQ(net.bias(theta, 0)(1), 7.0);
}

TEST(MlpInit, GlorotUniformWeightsZeroBiasesDeterministic) {
  const Mlp net({{4, 64, 2}, Activation::tanh});
  EXPECT_EQ(net.num_params(), 450);  // the paper's CartPole network
  std::mt19937_64 rng1(7), rng2(7);
  const Vector a = net.init_params(rng1);
  const Vector b = net.init_params(rng2);
  EXPECT_EQ(a, b);
  for (int l = 0; l < net.num_layers(); ++l) {
    const double limit = std::sqrt(6.0 / (net.fan_in(l) + net.fan_out(l)));
    const auto w = net.weights(a, l);
    EXPECT_LE(w.cwiseAbs().maxCoeff(), limit);
    EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.8 * limit);  // spread over the whole range
    EXPECT_TRUE(net.bias(a, l).isZero(0.0));
  }
}

TEST(MlpErrors, BadSpecsAndShapesAreRejected) {
  EXPECT_THROW(Mlp({{4}, Activation::tanh}), std::invalid_argument);
  EXPECT_THROW(Mlp({{4, 0, 2}, Activation::tanh}), std::invalid_argument);
  EXPECT_THROW(activation_from_string("sigmoid"), std::invalid_argument);
  EXPECT_EQ(activation_from_string("relu"), Activation::relu);
  const Mlp net({{3, 4, 2}, Activation::relu});
  MlpWorkspace ws;
  const Vector theta = Vector::Zero(net.num_params());
  const Matrix s = Matrix::Zero(2, 3);  // named: forward keeps a pointer to the states
  EXPECT_THROW(net.forward(Vector::Zero(5), s, ws), std::invalid_argument);
  const Matrix wrong_cols = Matrix::Zero(2, 4);
  EXPECT_THROW(net.forward(theta, wrong_cols, ws), std::invalid_argument);
  Matrix jv;
  EXPECT_THROW(net.jvp(theta, theta, ws, jv), std::invalid_argument);  // no forward pass yet
  net.forward(theta, s, ws);
  Vector g(net.num_params());
  EXPECT_THROW(net.vjp(theta, Matrix::Zero(3, 2), ws, g), std::invalid_argument);
}

// forward keeps a pointer to the states (MlpWorkspace::layer_input(0)): a temporary, or an Eigen
// expression that would be converted into one, would dangle, so it does not compile.
template <class States>
concept ForwardTakes = requires(const Mlp& net, const Vector& theta, States&& states,
                                MlpWorkspace& ws) {
  net.forward(theta, std::forward<States>(states), ws);
};
static_assert(ForwardTakes<const Matrix&>);
static_assert(ForwardTakes<Matrix&>);
static_assert(!ForwardTakes<Matrix>);
static_assert(!ForwardTakes<Matrix&&>);
static_assert(!ForwardTakes<decltype(Matrix::Zero(2, 3))>);
static_assert(!ForwardTakes<decltype(std::declval<const Matrix&>().topRows(2))>);

// Glorot-uniform through fisherkit::random's portable uniform: the same θ with any standard library
// (expected numbers from the definitions: std::mt19937_64 seeded 7, low + (high − low)·u).
TEST(MlpInit, FirstWeightsArePinned) {
  const Mlp net({{4, 64, 2}, Activation::tanh});
  std::mt19937_64 rng(7);
  const Vector theta = net.init_params(rng);
  EXPECT_EQ(theta[0], 0x1.358246f7d53ccp-3);
  EXPECT_EQ(theta[1], 0x1.1154b4ab79167p-2);
  EXPECT_EQ(theta[2], -0x1.d17d4ea4ac19ap-3);
}

// N(0, 1) weights are fisherkit::random::Normal's draws in θ's order, the biases taking none. The
// expected numbers come from the definition alone (an independent mt19937_64 and Marsaglia's polar
// method in IEEE doubles): draws 1-3, 256 and 257 of seed 7.
TEST(MlpInit, FirstNormalWeightsArePinned) {
  const Mlp net({{4, 64, 2}, Activation::tanh});
  std::mt19937_64 rng(7);
  const Vector theta = net.init_params(rng, Init::normal);
  EXPECT_EQ(theta[0], -0x1.f1f3c2f1a30bfp-1);
  EXPECT_EQ(theta[1], 0x1.bed1e6a2baf15p-1);
  EXPECT_EQ(theta[2], 0x1.74868e51a143dp+0);
  EXPECT_EQ(theta[net.bias_offset(0) - 1], -0x1.1f7cc679546e0p-2);
  EXPECT_EQ(theta[net.weight_offset(1)], -0x1.ad9bc0c8fc528p-1);
  for (int l = 0; l < net.num_layers(); ++l)
    for (int i = 0; i < net.fan_out(l); ++i) EXPECT_EQ(theta[net.bias_offset(l) + i], 0.0);
}

TEST(MlpInit, NormalWeightsHaveUnitVarianceAndTheDrawsOfTheSharedNormal) {
  // 201,000 weights of a fixed seed: the sample moments are fixed numbers; the bounds are some 5
  // standard errors wide, so they say "N(0, 1)" and not "U(±limit)" (variance 2 / (in + out)).
  const Mlp net({{400, 500, 2}, Activation::relu});
  std::mt19937_64 rng(11), same(11);
  const Vector theta = net.init_params(rng, Init::normal);
  random::Normal normal(same);
  double sum = 0, squares = 0;
  Eigen::Index weights = 0;
  for (int l = 0; l < net.num_layers(); ++l) {
    for (Eigen::Index i = 0; i < Eigen::Index(net.fan_out(l)) * net.fan_in(l); ++i) {
      const double w = theta[net.weight_offset(l) + i];
      ASSERT_EQ(w, normal());
      sum += w;
      squares += w * w;
      ++weights;
    }
    EXPECT_TRUE(theta.segment(net.bias_offset(l), net.fan_out(l)).isZero(0.0));
  }
  const double mean = sum / weights;
  EXPECT_LT(std::fabs(mean), 0.012);
  EXPECT_NEAR(squares / weights - mean * mean, 1.0, 0.016);
}

// fisher's N(0, 1) weights and the λmax estimators' start vectors are one construction kept in
// two places (solvers depends on nothing of ours): they must stay draw for draw the same.
TEST(MlpInit, TheSharedNormalIsTheEstimatorsNormal) {
  for (const std::uint64_t seed : {0u, 42u, 7u}) {
    std::mt19937_64 a(seed), b(seed);
    random::Normal shared(a);
    solvers::detail::PortableNormal estimators(b);
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(shared(), estimators()) << "seed " << seed;
  }
}

TEST(MlpInit, GlorotIsTheDefault) {
  const Mlp net({{4, 64, 2}, Activation::tanh});
  std::mt19937_64 a(7), b(7);
  EXPECT_EQ(net.init_params(a), net.init_params(b, Init::glorot));
  EXPECT_EQ(init_from_string("normal"), Init::normal);
  EXPECT_EQ(to_string(Init::glorot), "glorot");
  EXPECT_THROW(init_from_string("xavier"), std::invalid_argument);
}

class MlpDerivatives : public ::testing::TestWithParam<NetworkCase> {
 protected:
  void SetUp() override {
    net_ = std::make_unique<Mlp>(MlpSpec{GetParam().layers, GetParam().activation});
    std::mt19937_64 rng(1234);
    theta_ = random_params(*net_, rng);
    states_ = random_matrix(7, net_->inputs(), rng);
    v_ = random_vector(net_->num_params(), rng);
    u_ = random_matrix(7, net_->outputs(), rng);
    net_->forward(theta_, states_, ws_);
  }
  std::unique_ptr<Mlp> net_;
  Vector theta_, v_;
  Matrix states_, u_;
  MlpWorkspace ws_;
};

TEST_P(MlpDerivatives, JvpMatchesCentralDifferences) {
  Matrix jv;
  net_->jvp(theta_, v_, ws_, jv);
  const double h = 1e-6;
  const Matrix fd =
      ((*net_)(theta_ + h * v_, states_) - (*net_)(theta_ - h * v_, states_)) / (2 * h);
  EXPECT_LE(relative_error(jv, fd), 1e-6);
}

TEST_P(MlpDerivatives, VjpMatchesCentralDifferences) {
  Vector g(net_->num_params());
  net_->vjp(theta_, u_, ws_, g);
  const double h = 1e-6;
  Vector fd(net_->num_params());
  for (Eigen::Index c = 0; c < fd.size(); ++c) {
    Vector tp = theta_, tm = theta_;
    tp[c] += h;
    tm[c] -= h;
    fd[c] = (u_.cwiseProduct((*net_)(tp, states_)).sum() -
             u_.cwiseProduct((*net_)(tm, states_)).sum()) /
            (2 * h);
  }
  EXPECT_LE(relative_error(g, fd), 1e-6);
}

TEST_P(MlpDerivatives, JvpAndVjpAreAdjoint) {
  Matrix jv;
  net_->jvp(theta_, v_, ws_, jv);
  Vector jtu(net_->num_params());
  net_->vjp(theta_, u_, ws_, jtu);
  const double lhs = jv.cwiseProduct(u_).sum();
  const double rhs = v_.dot(jtu);
  EXPECT_LE(std::abs(lhs - rhs), 1e-12 * jv.norm() * u_.norm());
}

TEST_P(MlpDerivatives, ForwardIsCachedForLaterProducts) {
  // Products after an unrelated forward pass on another workspace still use ws_'s (θ, S).
  Matrix jv1, jv2;
  net_->jvp(theta_, v_, ws_, jv1);
  MlpWorkspace other;
  const Matrix s2 = states_ * 2.0;
  net_->forward(theta_, s2, other);
  net_->jvp(theta_, v_, ws_, jv2);
  EXPECT_EQ(jv1, jv2);
  EXPECT_EQ(ws_.output(), (*net_)(theta_, states_));
}

INSTANTIATE_TEST_SUITE_P(Networks, MlpDerivatives, ::testing::ValuesIn(testing::network_cases()),
                         [](const auto& info) { return testing::case_name(info.param); });

}  // namespace
}  // namespace fisherkit::fisher
