// The registered K-FAC method on a network's Fisher (FisherSource): exact where the Kronecker model
// is, the factored damping it applies, and on the paper's networks a finite descent direction.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/fisher_source.hpp"
#include "fisherkit/fisher/td_loss.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/kfac.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include "network_cases.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fisherkit::fisher {
namespace {

// blockdiag over the blocks of (a + π√d I) ⊗ (g + (√d/π) I) (π = 1 at d = 0 is immaterial), placed
// in θ's layout through the index maps: the matrix whose solve K-FAC's step is.
Matrix explicit_model(const std::vector<solvers::KroneckerBlock>& blocks, Eigen::Index p,
                      double d) {
  Matrix m = Matrix::Zero(p, p);
  for (const solvers::KroneckerBlock& blk : blocks) {
    const double pi = solvers::kfac_pi(blk.a, blk.g);
    Matrix a = blk.a, g = blk.g;
    a.diagonal().array() += pi * std::sqrt(d);
    g.diagonal().array() += std::sqrt(d) / pi;
    const Eigen::Index r = g.rows(), c = a.rows();
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i)
        for (Eigen::Index jj = 0; jj < c; ++jj)
          for (Eigen::Index ii = 0; ii < r; ++ii)
            m(blk.index[i + j * r], blk.index[ii + jj * r]) = a(j, jj) * g(i, ii);
  }
  return m;
}

solvers::SolveResult solve_with(std::string_view method, const FisherOperator& f, const Vector& g,
                                double d) {
  FisherSource source(f);
  solvers::SolveResult r;
  solvers::make_method(method, {})->solve(source, g, d, r);
  return r;
}

double angle(const Vector& x, const Vector& y) {
  const Vector a = x.normalized(), b = y.normalized();
  return 2 * std::atan2((a - b).norm(), (a + b).norm());
}

// A network with no hidden layer has δ_{ia} = e_a for every sample, so Σ_a δ δᵀ = I_k does not
// depend on the sample and F = (β²/n) Σ_i (h̄_i h̄_iᵀ) ⊗ I_k = A ⊗ G exactly, A = (1/n) Σ h̄ h̄ᵀ,
// G = β² I_k — for any batch and any k (k = 1 included). K-FAC is then exact at d = 0 (A is
// invertible once n ≥ inputs + 1 generic states), and at d > 0 it is exactly the solve of
// (A + π√d I) ⊗ (G + (√d/π) I) = F + d I + (√d/π) A ⊗ I + π√d I ⊗ G: not F + d I.
class LinearNetwork : public ::testing::TestWithParam<int> {};

TEST_P(LinearNetwork, KfacIsExactWhereTheKroneckerModelIs) {
  const Mlp net({{4, GetParam()}, Activation::tanh});
  std::mt19937_64 rng(51);
  const Vector theta = testing::random_params(net, rng);
  const Matrix states = testing::random_matrix(16, 4, rng);
  const Vector g = testing::random_vector(net.num_params(), rng);
  for (double beta : {1.0, 0.7}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const FisherOperator f(net, theta, states, beta);
    const Matrix fm = f.explicit_matrix();
    std::vector<solvers::KroneckerBlock> blocks;
    f.kronecker_factors(blocks);
    ASSERT_EQ(blocks.size(), 1u);
    EXPECT_LE((explicit_model(blocks, net.num_params(), 0) - fm).norm(), 1e-13 * fm.norm());

    const solvers::SolveResult k0 = solve_with("kfac", f, g, 0.0);
    ASSERT_EQ(k0.status, solvers::Status::approximate) << k0.message;
    const solvers::SolveResult exact0 = solvers::dense_cholesky(fm, g, 0.0);
    ASSERT_TRUE(exact0.ok()) << exact0.message;
    EXPECT_LE((k0.x - exact0.x).norm(), 1e-10 * exact0.x.norm());

    const double d = 1.0;
    const solvers::SolveResult k1 = solve_with("kfac", f, g, d);
    ASSERT_EQ(k1.status, solvers::Status::approximate) << k1.message;
    const Vector model1 = explicit_model(blocks, net.num_params(), d).llt().solve(g);
    EXPECT_LE((k1.x - model1).norm(), 1e-12 * model1.norm());
    const solvers::SolveResult exact1 = solvers::dense_cholesky(fm, g, d);
    EXPECT_GT((k1.x - exact1.x).norm(), 1e-3 * exact1.x.norm());
    EXPECT_GT(k1.stats.true_residual_norm, 1e-3 * g.norm());
  }
}

INSTANTIATE_TEST_SUITE_P(Outputs, LinearNetwork, ::testing::Values(1, 2),
                         [](const auto& info) { return "4_" + std::to_string(info.param); });

struct PaperNetwork {
  std::vector<int> layers;
  Activation activation;
};

class PaperNetworks : public ::testing::TestWithParam<PaperNetwork> {};

// The step on a TD-loss gradient: finite, a descent direction (gᵀx > 0, which any SPD model
// gives) and within 90° of the exact damped step; on 4-64-2 the solve of the explicit
// block-diagonal model in θ's layout.
TEST_P(PaperNetworks, TheStepIsAFiniteDescentDirection) {
  const Mlp net({GetParam().layers, GetParam().activation});
  std::mt19937_64 rng(52);
  const Vector theta = net.init_params(rng);
  const Eigen::Index n = 128;
  const Matrix states = testing::random_matrix(n, net.inputs(), rng);
  Eigen::VectorXi actions(n);
  for (Eigen::Index i = 0; i < n; ++i) actions[i] = static_cast<int>(i % net.outputs());
  const Vector targets = testing::random_vector(n, rng);
  Vector grad(net.num_params());
  TdLossWorkspace tdws;
  td_loss_and_gradient(net, theta, states, actions, targets, grad, tdws);
  const FisherOperator f(net, theta, states);
  for (double d : {6.0, 0.5}) {
    SCOPED_TRACE("d " + std::to_string(d));
    const solvers::SolveResult k = solve_with("kfac", f, grad, d);
    ASSERT_EQ(k.status, solvers::Status::approximate) << k.message;
    ASSERT_TRUE(k.x.allFinite());
    EXPECT_GT(grad.dot(k.x), 0);
    const solvers::SolveResult exact = solve_with("woodbury", f, grad, d);
    ASSERT_TRUE(exact.ok()) << exact.message;
    const double a = angle(k.x, exact.x);
    EXPECT_LT(a, std::numbers::pi / 2);
    RecordProperty("angle_to_exact_d" + std::to_string(static_cast<int>(d * 10)),
                   std::to_string(a));
    if (net.num_params() <= 1000) {
      std::vector<solvers::KroneckerBlock> blocks;
      f.kronecker_factors(blocks);
      const Vector model = explicit_model(blocks, net.num_params(), d).llt().solve(grad);
      EXPECT_LE((k.x - model).norm(), 1e-10 * model.norm());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperNetworks,
                         ::testing::Values(PaperNetwork{{4, 64, 2}, Activation::tanh},
                                           PaperNetwork{{6, 64, 64, 3}, Activation::tanh},
                                           PaperNetwork{{8, 256, 128, 4}, Activation::relu},
                                           PaperNetwork{{8, 256, 128, 4}, Activation::tanh}),
                         [](const auto& info) {
                           std::string name(to_string(info.param.activation));
                           for (int s : info.param.layers) {
                             name.push_back('_');  // (+= "_" + … trips GCC 12's -Wrestrict)
                             name.append(std::to_string(s));
                           }
                           return name;
                         });

// The Jacobi-preconditioned methods on a Fisher source reach their tolerance. Their iteration
// counts are recorded beside the unpreconditioned ones: F + d I is d I plus a low-rank part, a
// spectrum CG exploits and a diagonal scaling disturbs, so Jacobi need not save iterations here.
TEST(JacobiOnTheFisher, PreconditionedKrylovMeetsItsTolerance) {
  const Mlp net({{4, 64, 2}, Activation::tanh});
  std::mt19937_64 rng(53);
  const Vector theta = net.init_params(rng);
  const Matrix states = testing::random_matrix(128, 4, rng);
  const Vector g = testing::random_vector(net.num_params(), rng);
  const FisherOperator f(net, theta, states);
  const solvers::SolveResult exact = solve_with("woodbury", f, g, 0.05);
  for (const char* name : {"cg-jacobi", "minres-qlp-jacobi"}) {
    SCOPED_TRACE(name);
    FisherSource source(f);
    solvers::MethodSettings s;
    s.rtol = 1e-10;
    solvers::SolveResult r;
    solvers::make_method(name, s)->solve(source, g, 0.05, r);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LE((r.x - exact.x).norm(), 1e-6 * exact.x.norm());
    solvers::SolveResult plain;
    solvers::make_method(std::string_view(name).substr(0, std::string_view(name).rfind('-')), s)
        ->solve(source, g, 0.05, plain);
    ASSERT_TRUE(plain.ok()) << plain.message;
    RecordProperty(std::string(name) + "_iterations", r.stats.iterations);
    RecordProperty(std::string(name) + "_unpreconditioned_iterations", plain.stats.iterations);
  }
}

}  // namespace
}  // namespace fisherkit::fisher
