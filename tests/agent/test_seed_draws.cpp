// A seed means the same run with any standard library: the first draws of every engine a run
// uses, pinned — the stream seeds, the network's initialisation (init stream), ε-greedy's coin and
// action (exploration stream), the replay sampler (replay stream) and the first episode's reset
// (the environment's engine, seeded from (seed, episode)). The expected numbers were computed from
// the definitions alone: std::mt19937_64 as the standard specifies it, splitmix64 and the seeds of
// config.cpp, and fisherkit::random's mappings (tests/random pins those).

#include "fisherkit/agent/replay_memory.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/envs/acrobot.hpp"
#include "fisherkit/envs/cartpole.hpp"
#include "fisherkit/random/portable.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace fisherkit::agent;
namespace fr = fisherkit::random;

TEST(TrainerSeedDraws, TheStreamSeedsOfRunSeedZero) {
  EXPECT_EQ(stream_seed(0, 1), 10315370421729924357ULL);  // initialisation
  EXPECT_EQ(stream_seed(0, 2), 11634591692353360982ULL);  // exploration
  EXPECT_EQ(stream_seed(0, 3), 2448163544602346886ULL);   // replay
  EXPECT_EQ(episode_seed(0, 0), 17594792744251979538ULL);
  EXPECT_EQ(episode_seed(0, 1), 18335066106412069923ULL);
}

// Glorot-uniform through the portable uniform, layer by layer in θ's order; zero biases.
TEST(TrainerSeedDraws, InitialisationIsPinned) {
  Config c = make_preset("ngdqn-cg", "CartPole-v0");
  c.seed = 0;
  const Trainer t(c);
  const Eigen::VectorXd& theta = t.parameters();
  ASSERT_EQ(theta.size(), 4 * 64 + 64 + 64 * 2 + 2);
  EXPECT_EQ(theta[0], 0x1.a3a83665338a2p-3);  // U(±√(6/68))
  EXPECT_EQ(theta[1], 0x1.8f73b43b73b6ep-3);
  EXPECT_EQ(theta[2], 0x1.5bc4b8361959cp-4);
  EXPECT_EQ(theta[4 * 64 + 64], -0x1.ac830ea72010ap-3);  // layer 1's first weight, U(±√(6/66))
  EXPECT_EQ(theta.segment(4 * 64, 64), Eigen::VectorXd::Zero(64));
}

// ε-greedy: the coin u < ε, then (exploring) the action ⌊2u⌋; the first episode starts at ε = 1.
TEST(TrainerSeedDraws, ExplorationDrawsArePinned) {
  fr::Engine e(stream_seed(0, 2));
  EXPECT_EQ(fr::unit(e), 0x1.272b1fc91d320p-6);
  EXPECT_EQ(fr::integer(e, 0, 2), 0);
  EXPECT_EQ(fr::integer(e, 0, 2), 0);
  fr::Engine f(stream_seed(0, 2));
  EXPECT_TRUE(fr::bernoulli(f, 1.0));
}

// The replay sampler: ⌊u·size⌋ per index with replacement; Floyd's algorithm without.
TEST(TrainerSeedDraws, ReplayDrawsArePinned) {
  ReplayMemory full(2000, 1), ten(10, 1);
  const Eigen::VectorXd s = Eigen::VectorXd::Zero(1);
  for (int i = 0; i < 1000; ++i) full.push(s, 0, i, s, false);
  for (int i = 0; i < 10; ++i) ten.push(s, 0, i, s, false);
  std::vector<int> idx;
  std::mt19937_64 r(stream_seed(0, 3));
  full.sample_indices(5, true, r, idx);
  EXPECT_EQ(idx, (std::vector<int>{85, 199, 768, 614, 266}));
  std::mt19937_64 q(stream_seed(0, 3));
  ten.sample_indices(3, false, q, idx);
  EXPECT_EQ(idx, (std::vector<int>{0, 1, 7}));  // t = 0, 1, then 0 again: taken, so j = 7
}

// The first episode's reset, as the trainer seeds it (and each environment's reset(0)).
TEST(TrainerSeedDraws, ResetDrawsArePinned) {
  fisherkit::envs::CartPole cartpole;
  cartpole.reset(episode_seed(0, 0));
  EXPECT_EQ(cartpole.state(), (std::vector<double>{0x1.8e59b69da7c02p-5, -0x1.48205e7569f50p-9,
                                                   0x1.01d5f4c5e1cb6p-5, 0x1.3524457744220p-6}));
  cartpole.reset(0);
  EXPECT_EQ(cartpole.state(), (std::vector<double>{-0x1.16b280ba42608p-5, 0x1.932a54c0c7366p-5,
                                                   -0x1.792f5fb365c38p-5, 0x1.3f787363f1cc8p-7}));
  fisherkit::envs::Acrobot acrobot;  // U(±0.1) rounded to float32
  acrobot.reset(episode_seed(0, 0));
  EXPECT_EQ(acrobot.state(),
            (std::vector<double>{0x1.8e59b6p-4, -0x1.48205ep-8, 0x1.01d5f4p-4, 0x1.352446p-5}));
  acrobot.reset(0);
  EXPECT_EQ(acrobot.state(),
            (std::vector<double>{-0x1.16b28p-4, 0x1.932a54p-4, -0x1.792f6p-4, 0x1.3f7874p-6}));
}
