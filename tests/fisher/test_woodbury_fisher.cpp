// The Woodbury solver driven by the Fisher factor (layer-wise Gram, JVP, VJP; J never formed)
// agrees with a dense Cholesky of the explicit F + d I.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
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

INSTANTIATE_TEST_SUITE_P(Networks, WoodburyFisherTest,
                         ::testing::ValuesIn(testing::network_cases()),
                         [](const auto& info) { return testing::case_name(info.param); });

}  // namespace
}  // namespace fisherkit::fisher
