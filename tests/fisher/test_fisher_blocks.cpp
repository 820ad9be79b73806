// F's diagonal and K-FAC factors from the layer structure (fisher_blocks.hpp), J never formed,
// against what the explicit J and per-sample quantities give: on the test networks and the
// paper's three (4-64-2, 6-64-64-3, 8-256-128-4).

#include "fisherkit/fisher/fisher_blocks.hpp"

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/fisher_source.hpp"
#include "fisherkit/fisher/jacobian.hpp"

#include "network_cases.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace fisherkit::fisher {
namespace {

using testing::NetworkCase;

std::vector<NetworkCase> cases_with_the_papers_networks() {
  std::vector<NetworkCase> cases = testing::network_cases();
  for (Activation a : {Activation::tanh, Activation::relu}) {
    cases.push_back({{4, 64, 2}, a});
    cases.push_back({{6, 64, 64, 3}, a});
    cases.push_back({{8, 256, 128, 4}, a});
  }
  return cases;
}

// The network evaluated by hand, sample by sample: the inputs of every layer.
std::vector<Matrix> layer_inputs(const Mlp& net, const Vector& theta, const Matrix& states) {
  std::vector<Matrix> h{states};
  for (int l = 0; l + 1 < net.num_layers(); ++l) {
    Matrix z = h.back() * net.weights(theta, l).transpose();
    z.rowwise() += net.bias(theta, l).transpose();
    h.push_back(net.spec().activation == Activation::tanh ? Matrix(z.array().tanh())
                                                          : Matrix(z.cwiseMax(0.0)));
  }
  return h;
}

class FisherBlocks : public ::testing::TestWithParam<NetworkCase> {
 protected:
  Mlp net{{GetParam().layers, GetParam().activation}};
};

TEST_P(FisherBlocks, TheDiagonalIsTheExplicitJacobiansColumnSquares) {
  std::mt19937_64 rng(41);
  const Vector theta = testing::random_params(net, rng);
  for (Eigen::Index n : {1, 32}) {
    const Matrix states = testing::random_matrix(n, net.inputs(), rng);
    for (double beta : {1.0, 0.6}) {
      SCOPED_TRACE("n " + std::to_string(n) + " beta " + std::to_string(beta));
      const FisherOperator f(net, theta, states, beta);
      const Vector expect = f.scale() * f.jacobian().colwise().squaredNorm().transpose();
      Vector d;
      f.diagonal(d);
      ASSERT_EQ(d.size(), net.num_params());
      // Sums of non-negative terms: every entry to rounding, the zeros (dead ReLU units) exactly.
      for (Eigen::Index i = 0; i < d.size(); ++i) {
        if (expect[i] == 0) {
          ASSERT_EQ(d[i], 0) << i;
        } else {
          ASSERT_LE(std::abs(d[i] - expect[i]), 1e-12 * expect[i]) << i;
        }
      }
      FisherSource source(f);
      Vector from_source;
      source.diagonal(from_source);
      EXPECT_TRUE(from_source == d);
    }
  }
}

// A_l = (1/n) Σ h̄ h̄ᵀ from the hand-evaluated layer inputs and G_l = (β²/n) Σ δ δᵀ from the
// explicit J: its bias columns of layer l are the sensitivities δ_{ia}.
TEST_P(FisherBlocks, TheKfacFactorsArePerSampleSecondMoments) {
  std::mt19937_64 rng(42);
  const Vector theta = testing::random_params(net, rng);
  const Eigen::Index n = 12;
  const Eigen::Index k = net.outputs();
  const Matrix states = testing::random_matrix(n, net.inputs(), rng);
  const double beta = 0.8;
  const FisherOperator f(net, theta, states, beta);
  const Matrix jac = f.jacobian();
  const std::vector<Matrix> h = layer_inputs(net, theta, states);
  std::vector<solvers::KroneckerBlock> blocks;
  f.kronecker_factors(blocks);
  ASSERT_EQ(blocks.size(), static_cast<std::size_t>(net.num_layers()));
  for (int l = 0; l < net.num_layers(); ++l) {
    SCOPED_TRACE("layer " + std::to_string(l));
    const Eigen::Index in = net.fan_in(l), out = net.fan_out(l);
    Matrix a = Matrix::Zero(in + 1, in + 1), g = Matrix::Zero(out, out);
    for (Eigen::Index i = 0; i < n; ++i) {
      Vector hbar(in + 1);
      hbar << h[l].row(i).transpose(), 1.0;
      a += hbar * hbar.transpose() / static_cast<double>(n);
      for (Eigen::Index o = 0; o < k; ++o) {
        const Vector delta = jac.row(i * k + o).segment(net.bias_offset(l), out).transpose();
        g += beta * beta * delta * delta.transpose() / static_cast<double>(n);
      }
    }
    const solvers::KroneckerBlock& blk = blocks[static_cast<std::size_t>(l)];
    EXPECT_LE((blk.a - a).norm(), 1e-12 * a.norm());
    EXPECT_LE((blk.g - g).norm(), 1e-12 * std::max(g.norm(), 1e-300));
    EXPECT_TRUE(blk.a == blk.a.transpose());
    EXPECT_TRUE(blk.g == blk.g.transpose());
  }
}

// The index maps put [W b] where θ keeps it: entry (r, c) of the explicit F over a layer's
// parameters, F(index[r], index[c]) = s J(:, index[r])ᵀ J(:, index[c]), is
// (β²/n) Σ_i h̄_i(m) h̄_i(m') (Σ_a δ_{ia}(o) δ_{ia}(o')) for r = o + m·out, c = o' + m'·out, and the
// maps tile θ. Up to 300 positions per layer, spread over the block, keep the big networks quick.
TEST_P(FisherBlocks, TheIndexMapsFollowThetasLayout) {
  std::mt19937_64 rng(43);
  const Vector theta = testing::random_params(net, rng);
  const Eigen::Index n = 5;
  const Eigen::Index k = net.outputs();
  const Matrix states = testing::random_matrix(n, net.inputs(), rng);
  const double beta = 1.3;
  const FisherOperator f(net, theta, states, beta);
  const Matrix jac = f.jacobian();
  const std::vector<Matrix> h = layer_inputs(net, theta, states);
  std::vector<solvers::KroneckerBlock> blocks;
  f.kronecker_factors(blocks);
  std::vector<int> seen(static_cast<std::size_t>(net.num_params()), 0);
  for (int l = 0; l < net.num_layers(); ++l) {
    SCOPED_TRACE("layer " + std::to_string(l));
    const solvers::KroneckerBlock& blk = blocks[static_cast<std::size_t>(l)];
    const Eigen::Index in = net.fan_in(l), out = net.fan_out(l), size = out * (in + 1);
    ASSERT_EQ(static_cast<Eigen::Index>(blk.index.size()), size);
    for (Eigen::Index i : blk.index) ++seen[static_cast<std::size_t>(i)];
    auto hbar = [&](Eigen::Index i, Eigen::Index m) { return m < in ? h[l](i, m) : 1.0; };
    auto delta = [&](Eigen::Index i, Eigen::Index a, Eigen::Index o) {
      return jac(i * k + a, net.bias_offset(l) + o);
    };
    const Eigen::Index step = std::max<Eigen::Index>(1, size / 300);
    double worst = 0, largest = 0;
    for (Eigen::Index r = 0; r < size; r += step)
      for (Eigen::Index c = 0; c < size; c += step) {
        const Eigen::Index o = r % out, m = r / out, oo = c % out, mm = c / out;
        double expect = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
          double y = 0;
          for (Eigen::Index a = 0; a < k; ++a) y += delta(i, a, o) * delta(i, a, oo);
          expect += f.scale() * hbar(i, m) * hbar(i, mm) * y;
        }
        const double got = f.scale() * jac.col(blk.index[static_cast<std::size_t>(r)])
                                           .dot(jac.col(blk.index[static_cast<std::size_t>(c)]));
        worst = std::max(worst, std::abs(got - expect));
        largest = std::max(largest, std::abs(expect));
      }
    EXPECT_GT(largest, 0);
    EXPECT_LE(worst, 1e-12 * largest);
  }
  for (int s : seen) ASSERT_EQ(s, 1);
}

INSTANTIATE_TEST_SUITE_P(Networks, FisherBlocks,
                         ::testing::ValuesIn(cases_with_the_papers_networks()),
                         [](const auto& info) { return testing::case_name(info.param); });

}  // namespace
}  // namespace fisherkit::fisher
