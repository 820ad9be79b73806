// K-FAC's solve on given Kronecker blocks (kfac.hpp): the factored damping and its π, the index
// maps, the degenerate blocks, misuse, and the registered method on a source that gives blocks.
#include "fisherkit/solvers/kfac.hpp"

#include "exact_problems.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace fisherkit::solvers {
namespace {

using ::testing::HasSubstr;
using testing::random_matrix;
using testing::random_vector;
using testing::relative_error;

Matrix random_spd(Eigen::Index n, double scale, std::uint64_t seed) {
  const Matrix m = random_matrix(n + 3, n, seed);
  return scale * m.transpose() * m / static_cast<double>(n + 3);
}

// The block's unknowns as the r × c matrix V, column-major through the index map.
Matrix gather(const KroneckerBlock& blk, const Vector& x) {
  const Eigen::Index r = blk.g.rows(), c = blk.a.rows();
  Matrix v(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) v(i, j) = x[blk.index[i + j * r]];
  return v;
}

// The model with factored damping as one explicit n × n matrix in x's layout:
// blockdiag over blocks of (a + π√d I) ⊗ (g + (√d/π) I), placed through the index maps.
Matrix explicit_model(const std::vector<KroneckerBlock>& blocks, Eigen::Index n, double d) {
  Matrix m = Matrix::Zero(n, n);
  for (const KroneckerBlock& blk : blocks) {
    const double pi = kfac_pi(blk.a, blk.g);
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

// Two blocks (3 × 4 and 2 × 5 unknowns) interleaved through a random permutation of 22 unknowns:
// the method may assume no layout.
std::vector<KroneckerBlock> two_blocks(std::uint64_t seed) {
  std::vector<Eigen::Index> perm(22);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(seed));
  std::vector<KroneckerBlock> blocks(2);
  blocks[0] = {random_spd(4, 2.0, seed + 1), random_spd(3, 0.05, seed + 2), {}};
  blocks[1] = {random_spd(5, 30.0, seed + 3), random_spd(2, 1.0, seed + 4), {}};
  blocks[0].index.assign(perm.begin(), perm.begin() + 12);
  blocks[1].index.assign(perm.begin() + 12, perm.end());
  return blocks;
}

TEST(KfacPi, IsTheRatioOfTheFactorsMeanEigenvalues) {
  Matrix a = Matrix::Identity(3, 3) * 2.0;  // tr a / 3 = 2
  Matrix g(2, 2);
  g << 0.5, 0.1, 0.1, 0.0;  // tr g / 2 = 0.25
  EXPECT_DOUBLE_EQ(kfac_pi(a, g), std::sqrt(2.0 / 0.25));
  EXPECT_THROW(kfac_pi(a, Matrix::Zero(2, 2)), std::invalid_argument);
}

// One block with diagonal factors: x(i, j) = b(i, j) / ((g_i + √d/π)(a_j + π√d)), by hand. The
// input-side factor a gets π√d (Martens & Grosse §6.3); with the two swapped this fails.
TEST(Kfac, FactoredDampingGivesTheInputSideFactorPiRootD) {
  KroneckerBlock blk;
  blk.a = Vector::LinSpaced(3, 1.0, 9.0).asDiagonal();  // tr / dim = 5
  blk.g = Vector::LinSpaced(2, 0.1, 0.3).asDiagonal();  // tr / dim = 0.2
  blk.index = {0, 1, 2, 3, 4, 5};
  const double d = 4.0, pi = std::sqrt(5.0 / 0.2);
  const Vector b = random_vector(6, 1);
  const SolveResult r = kfac_solve({blk}, b, d);
  ASSERT_EQ(r.status, Status::approximate) << r.message;
  EXPECT_TRUE(r.ok());
  for (Eigen::Index j = 0; j < 3; ++j)
    for (Eigen::Index i = 0; i < 2; ++i) {
      const double expect = b[i + 2 * j] / ((blk.g(i, i) + 2.0 / pi) * (blk.a(j, j) + pi * 2.0));
      EXPECT_NEAR(r.x[i + 2 * j], expect, 1e-15 * std::abs(expect)) << i << ", " << j;
    }
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_EQ(r.stats.operator_applications, 0);
  EXPECT_NEAR(r.stats.xnorm, r.x.norm(), 1e-15);
}

// a → c a, g → g / c leaves the model a ⊗ g unchanged, and π's split leaves the step unchanged.
TEST(Kfac, TheStepIsInvariantUnderRescalingTheFactorsAgainstEachOther) {
  const std::vector<KroneckerBlock> blocks = two_blocks(7);
  const Vector b = random_vector(22, 8);
  const SolveResult ref = kfac_solve(blocks, b, 0.3);
  ASSERT_EQ(ref.status, Status::approximate);
  for (double c : {1e-3, 0.5, 40.0}) {
    std::vector<KroneckerBlock> scaled = blocks;
    for (KroneckerBlock& blk : scaled) {
      blk.a *= c;
      blk.g /= c;
    }
    const SolveResult r = kfac_solve(scaled, b, 0.3);
    EXPECT_LT(relative_error(r.x, ref.x), 1e-12) << c;
  }
}

TEST(Kfac, SolvesTheExplicitModelWithFactoredDampingThroughTheIndexMaps) {
  const std::vector<KroneckerBlock> blocks = two_blocks(11);
  const Vector b = random_vector(22, 12);
  for (double d : {0.0, 0.01, 1.0, 100.0}) {
    SCOPED_TRACE(d);
    const SolveResult r = kfac_solve(blocks, b, d);
    ASSERT_EQ(r.status, Status::approximate) << r.message;
    const Vector expect = explicit_model(blocks, 22, d).llt().solve(b);
    EXPECT_LT(relative_error(r.x, expect), 1e-12);
  }
  // At d = 0 that is the undamped model a ⊗ g itself.
  const SolveResult r0 = kfac_solve(blocks, b, 0.0);
  for (const KroneckerBlock& blk : blocks) {
    const Matrix v = gather(blk, r0.x);
    EXPECT_LT((blk.g * v * blk.a - gather(blk, b)).norm(), 1e-12 * gather(blk, b).norm());
  }
}

TEST(Kfac, ReusedWorkspaceGivesTheSameBits) {
  const std::vector<KroneckerBlock> blocks = two_blocks(13);
  const Vector b = random_vector(22, 14);
  KfacWorkspace ws;
  SolveResult first, again;
  kfac_solve(blocks, b, 0.5, ws, first);
  kfac_solve(two_blocks(99), random_vector(22, 15), 2.0, ws, again);
  kfac_solve(blocks, b, 0.5, ws, again);
  EXPECT_TRUE(first.x == again.x);
}

TEST(Kfac, AZeroFactorIsAZeroBlockOfTheModel) {
  std::vector<KroneckerBlock> blocks = two_blocks(17);
  blocks[1].g.setZero();  // a layer whose output sensitivities vanish (dead units)
  const Vector b = random_vector(22, 18);
  const SolveResult r = kfac_solve(blocks, b, 0.25);
  ASSERT_EQ(r.status, Status::approximate) << r.message;
  EXPECT_LT((gather(blocks[1], r.x) - gather(blocks[1], b) / 0.25).norm(), 1e-15 * b.norm());
  // The other block is solved as before.
  const SolveResult alone = kfac_solve(two_blocks(17), b, 0.25);
  EXPECT_TRUE(gather(blocks[0], r.x) == gather(blocks[0], alone.x));

  const SolveResult undamped = kfac_solve(blocks, b, 0.0);
  EXPECT_EQ(undamped.status, Status::not_positive_definite);
  EXPECT_THAT(undamped.message, HasSubstr("block 1"));
  EXPECT_TRUE(undamped.x.array().isNaN().all());
}

TEST(Kfac, ASingularFactorAtZeroDampingIsNotPositiveDefinite) {
  std::vector<KroneckerBlock> blocks = two_blocks(19);
  const Matrix u = random_matrix(4, 2, 20);
  blocks[0].a = u * u.transpose();  // rank 2 of 4
  const SolveResult r = kfac_solve(blocks, random_vector(22, 21), 0.0);
  EXPECT_EQ(r.status, Status::not_positive_definite);
  EXPECT_THAT(r.message, HasSubstr("block 0"));
  EXPECT_TRUE(r.x.array().isNaN().all());
  EXPECT_EQ(kfac_solve(blocks, random_vector(22, 21), 1e-3).status, Status::approximate);
}

TEST(Kfac, NonFiniteInputsAndAZeroRightHandSideAreStatuses) {
  const std::vector<KroneckerBlock> blocks = two_blocks(23);
  Vector b = random_vector(22, 24);
  b[5] = std::nan("");
  EXPECT_EQ(kfac_solve(blocks, b, 1.0).status, Status::non_finite);
  std::vector<KroneckerBlock> bad = blocks;
  bad[1].a(0, 0) = INFINITY;
  const SolveResult r = kfac_solve(bad, random_vector(22, 24), 1.0);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_THAT(r.message, HasSubstr("block 1"));
  const SolveResult zero = kfac_solve(blocks, Vector::Zero(22), 1.0);
  EXPECT_EQ(zero.status, Status::zero_rhs);
  EXPECT_TRUE(zero.x.isZero(0));
}

TEST(Kfac, BlocksThatDoNotTileTheUnknownsAreMisuse) {
  const Vector b = random_vector(22, 25);
  auto refused = [&](std::vector<KroneckerBlock> blocks, const char* words) {
    try {
      kfac_solve(blocks, b, 1.0);
      ADD_FAILURE() << "expected std::invalid_argument: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(words));
    }
  };
  std::vector<KroneckerBlock> blocks = two_blocks(26);
  blocks[1].index[3] = blocks[0].index[0];
  refused(blocks, "more than one block");
  blocks = two_blocks(26);
  blocks[1].index.pop_back();
  refused(blocks, "index map has 9 entries, expected 10");
  blocks = two_blocks(26);
  blocks.pop_back();
  refused(blocks, "cover 12 of the 22");
  blocks = two_blocks(26);
  blocks[0].index[0] = 22;
  refused(blocks, "outside");
  blocks = two_blocks(26);
  blocks[0].g = Matrix::Identity(3, 4);
  refused(blocks, "square");
  EXPECT_THROW(kfac_solve(two_blocks(26), b, -1.0), std::invalid_argument);
}

// A source whose A is exactly its Kronecker model, as a network without hidden layers gives.
class KroneckerSource final : public SystemSource {
 public:
  explicit KroneckerSource(std::vector<KroneckerBlock> blocks, Eigen::Index n)
      : blocks_(std::move(blocks)), a_(explicit_model(blocks_, n, 0.0)) {}
  Eigen::Index size() const override { return a_.rows(); }
  bool provides(Input i) const override { return i == Input::products || i == Input::kronecker; }
  void apply(ConstVectorRef x, VectorRef y) override { y.noalias() = a_ * x; }
  void kronecker_factors(std::vector<KroneckerBlock>& blocks) override { blocks = blocks_; }

 private:
  std::vector<KroneckerBlock> blocks_;
  Matrix a_;
};

TEST(KfacMethod, IsRegisteredAsApproximateAndReportsHowFarItsStepIsFromSolvingA) {
  const MethodInfo& m = method("kfac");
  EXPECT_TRUE(m.approximate);
  EXPECT_FALSE(m.exact);
  EXPECT_FALSE(m.iterative());
  KroneckerSource source(two_blocks(31), 22);
  const Vector b = random_vector(22, 32);
  const double d = 0.5;
  MethodSettings settings;  // verify_at_exit: one product for the true residual
  SolveResult r;
  m.make(settings)->solve(source, b, d, r);
  ASSERT_EQ(r.status, Status::approximate) << r.message;
  EXPECT_LT(relative_error(r.x, kfac_solve(two_blocks(31), b, d).x), 1e-15);
  EXPECT_EQ(r.stats.operator_applications, 1);
  Vector ax(22);
  source.apply(r.x, ax);
  EXPECT_NEAR(r.stats.true_residual_norm, (b - ax - d * r.x).norm(), 1e-12 * b.norm());
  // Factored damping is not d I: the step does not solve (A + d I) x = b.
  EXPECT_GT(r.stats.true_residual_norm, 1e-3 * b.norm());
  EXPECT_GT(r.stats.seconds, 0);

  settings.verify_at_exit = false;
  m.make(settings)->solve(source, b, d, r);
  EXPECT_EQ(r.stats.operator_applications, 0);
  EXPECT_EQ(r.stats.true_residual_norm, -1);
}

TEST(KfacMethod, IsRefusedBySourcesWithoutKroneckerFactors) {
  const Matrix j = random_matrix(8, 5, 33);
  FactorSystem factor(j);
  SolveResult r;
  try {
    make_method("kfac", {})->solve(factor, random_vector(5, 34), 1.0, r);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(std::string(to_string(Input::kronecker))));
  }
  EXPECT_FALSE(method("kfac").runs_on(factor));
}

}  // namespace
}  // namespace fisherkit::solvers
