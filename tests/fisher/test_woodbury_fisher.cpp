// The Woodbury solver driven by the Fisher factor (layer-wise Gram, JVP, VJP; J never formed)
// agrees with a dense Cholesky of the explicit F + d I.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/fisher_source.hpp"
#include "fisherkit/fisher/td_loss.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/method_registry.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include "network_cases.hpp"

#include <gtest/gtest.h>

namespace fisherkit::fisher {
namespace {

using testing::NetworkCase;

class WoodburyFisherTest : public ::testing::TestWithParam<NetworkCase> {};

TEST_P(WoodburyFisherTest, MatchesTheDenseSolve) {
  const Mlp net({GetParam().layers, GetParam().activation});
  std::mt19937_64 rng(2024);
  const Vector theta = testing::random_params(net, rng);
  for (Eigen::Index n : {3, 8}) {  // J with fewer and (for the small nets) more rows than p
    const Matrix states = testing::random_matrix(n, net.inputs(), rng);
    const Vector g = testing::random_vector(net.num_params(), rng);
    for (double beta : {1.0, 0.6}) {
      const FisherOperator f(net, theta, states, beta);
      const FisherFactor factor = f.factor();
      const Matrix dense_f = f.explicit_matrix();
      solvers::WoodburySolver<FisherFactor> woodbury(factor, {.scale = factor.scale()});
      for (double damping : {6.0, 0.5, 0.05}) {
        SCOPED_TRACE("n " + std::to_string(n) + " beta " + std::to_string(beta) + " d " +
                     std::to_string(damping));
        const solvers::SolveResult w = woodbury.solve(g, damping);
        const solvers::SolveResult d = solvers::dense_cholesky(dense_f, g, damping);
        ASSERT_TRUE(w.ok()) << w.message;
        ASSERT_TRUE(d.ok()) << d.message;
        EXPECT_LE((w.x - d.x).norm(), 1e-10 * d.x.norm());
      }
    }
  }
}

// The TD gradient handed with its output weights: the source gives them as the cotangent of that
// very vector only, Jᵀ c is the gradient bit for bit, and the registered woodbury method steps
// from them to the dense solve's answer.
TEST_P(WoodburyFisherTest, StepsFromTheTdGradientsOutputWeights) {
  const Mlp net({GetParam().layers, GetParam().activation});
  std::mt19937_64 rng(77);
  const Vector theta = testing::random_params(net, rng);
  const Eigen::Index n = 8;
  const Matrix states = testing::random_matrix(n, net.inputs(), rng);
  Eigen::VectorXi actions(n);
  for (Eigen::Index i = 0; i < n; ++i) actions[i] = static_cast<int>(i % net.outputs());
  const Vector targets = testing::random_vector(n, rng);
  TdLossWorkspace ws;
  Vector g(net.num_params());
  td_loss_and_gradient(net, theta, states, actions, targets, g, ws);
  const FisherOperator f(net, theta, ws.net);
  Vector c;
  cotangent_rows(ws.output_weights, c);

  FisherSource source(f, g, c);
  ASSERT_EQ(source.rhs_cotangent(g), &c);
  const Vector copy = g;
  EXPECT_EQ(source.rhs_cotangent(copy), nullptr) << "another vector, even an equal one";
  EXPECT_EQ(FisherSource(f).rhs_cotangent(g), nullptr);
  Vector jt_c(net.num_params());
  source.factor_multiply_transpose(c, jt_c);
  EXPECT_EQ(jt_c, g);

  const auto method = solvers::method("woodbury").make(solvers::MethodSettings{});
  solvers::SolveResult from_c, from_g;
  method->solve(source, g, 0.5, from_c);
  FisherSource plain(f);
  method->solve(plain, g, 0.5, from_g);
  ASSERT_TRUE(from_c.ok()) << from_c.message;
  ASSERT_TRUE(from_g.ok()) << from_g.message;
  EXPECT_NE(from_c.message.find("from b = Jᵀ c"), std::string::npos) << from_c.message;
  EXPECT_EQ(from_g.message.find("from b = Jᵀ c"), std::string::npos) << from_g.message;
  const solvers::SolveResult d = solvers::dense_cholesky(f.explicit_matrix(), g, 0.5);
  EXPECT_LE((from_c.x - d.x).norm(), 1e-10 * d.x.norm());
  EXPECT_LE((from_g.x - d.x).norm(), 1e-10 * d.x.norm());

  Vector short_c = Vector::Zero(c.size() - 1);
  EXPECT_THROW(FisherSource(f, g, short_c), std::invalid_argument);
  const Vector short_g = Vector::Zero(g.size() - 1);
  EXPECT_THROW(FisherSource(f, short_g, c), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Networks, WoodburyFisherTest,
                         ::testing::ValuesIn(testing::network_cases()),
                         [](const auto& info) { return testing::case_name(info.param); });

}  // namespace
}  // namespace fisherkit::fisher
