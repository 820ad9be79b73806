#include "fisherkit/agent/huber.hpp"
#include "fisherkit/fisher/td_loss.hpp"

#include <gtest/gtest.h>

using namespace fisherkit::agent;

TEST(Huber, QuadraticInsideLinearOutside) {
  EXPECT_DOUBLE_EQ(huber(0.5), 0.125);
  EXPECT_DOUBLE_EQ(huber(-1.0), 0.5);
  EXPECT_DOUBLE_EQ(huber(3.0), 2.5);  // 1 · (3 − 0.5)
  EXPECT_DOUBLE_EQ(huber(-3.0), 2.5);
  EXPECT_DOUBLE_EQ(huber(3.0, 2.0), 4.0);  // 2 · (3 − 1)
}

TEST(Huber, DerivativeIsTheErrorClippedToDelta) {
  EXPECT_DOUBLE_EQ(huber_derivative(0.25), 0.25);
  EXPECT_DOUBLE_EQ(huber_derivative(5.0), 1.0);
  EXPECT_DOUBLE_EQ(huber_derivative(-5.0), -1.0);
  for (double e : {-2.3, -0.7, 0.1, 1.9}) {
    const double h = 1e-6;
    EXPECT_NEAR(huber_derivative(e), (huber(e + h) - huber(e - h)) / (2 * h), 1e-8);
  }
}

// DQN's TD losses as fisher::td_loss_and_gradient's per-residual losses.
TEST(Huber, ResidualLossesAreHuberAndTheSquare) {
  static_assert(fisherkit::fisher::ResidualLoss<HuberResidualLoss>);
  static_assert(fisherkit::fisher::ResidualLoss<SquaredResidualLoss>);
  for (double e : {-3.0, -1.0, -0.4, 0.0, 0.3, 1.0, 2.5}) {
    EXPECT_EQ(HuberResidualLoss{}.value(e), huber(e));
    EXPECT_EQ(HuberResidualLoss{2.0}.value(e), huber(e, 2.0));
    EXPECT_EQ(HuberResidualLoss{2.0}.derivative(e), huber_derivative(e, 2.0));
    EXPECT_EQ(SquaredResidualLoss{}.value(e), e * e);
    EXPECT_EQ(SquaredResidualLoss{}.derivative(e), 2.0 * e);
  }
}

TEST(Clipping, GlobalNormScalesOnlyWhenAbove) {
  Eigen::VectorXd g(2);
  g << 30.0, 40.0;  // norm 50
  EXPECT_DOUBLE_EQ(clip_global_norm(g, 10.0), 50.0);
  EXPECT_NEAR(g.norm(), 10.0, 1e-14);
  EXPECT_NEAR(g[0] / g[1], 0.75, 1e-15);
  Eigen::VectorXd small(2);
  small << 3.0, 4.0;
  clip_global_norm(small, 10.0);
  EXPECT_DOUBLE_EQ(small[0], 3.0);
}

TEST(Clipping, PerTensorClipsEachSegmentOnItsOwn) {
  // A 2-1-1 network: W0 (1×2), b0 (1), W1 (1×1), b1 (1).
  const auto seg = mlp_tensor_segments({2, 1, 1});
  ASSERT_EQ(seg.size(), 4u);
  EXPECT_EQ(seg[0], std::make_pair(Eigen::Index(0), Eigen::Index(2)));
  EXPECT_EQ(seg[1], std::make_pair(Eigen::Index(2), Eigen::Index(1)));
  EXPECT_EQ(seg[3], std::make_pair(Eigen::Index(4), Eigen::Index(1)));
  Eigen::VectorXd g(5);
  g << 60.0, 80.0, 5.0, -20.0, 0.0;
  clip_per_tensor(g, seg, 10.0);
  EXPECT_NEAR(g.head(2).norm(), 10.0, 1e-13);
  EXPECT_DOUBLE_EQ(g[2], 5.0);
  EXPECT_DOUBLE_EQ(g[3], -10.0);
  EXPECT_DOUBLE_EQ(g[4], 0.0);
}

TEST(Clipping, SegmentsCoverTheCartPoleNetwork) {
  const auto seg = mlp_tensor_segments({4, 64, 2});
  EXPECT_EQ(seg.back().first + seg.back().second, 450);  // ngdqn.md §6: p = 450
}
