// The training loop allocates nothing per step once warmed up: global operator new is replaced in
// this executable and counted, and so (with glibc) are malloc, calloc and realloc — Eigen's heap
// allocations and the C library's — around 1,000 environment steps with their updates, for NGDQN
// with the MINRES-QLP and CG steppers and for DQN with a target network. Episode boundaries
// (the environment's reset, the episode record) are outside the counted steps. The network passes
// run on Eigen's matrix multiply here; on the BLAS's (fisher/gemm_backend.hpp) fisherkit's own
// code still allocates nothing, and OpenBLAS's interface takes small work buffers from malloc —
// at most one per step, glibc's recycled chunks, not fresh pages.
#include "fisherkit/test_support/allocation_counter.hpp"

#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/fisher/gemm_backend.hpp"

#include <gtest/gtest.h>

using namespace fisherkit::agent;
using fisherkit::test_support::AllocationWatch;
using fisherkit::test_support::kCountsMalloc;

namespace {

struct Counts {
  long news = 0, mallocs = 0;
  std::int64_t steps = 0, updates = 0;
};

// Warms up for `warmup` episodes, then counts the allocations inside `steps` calls of step() (a
// step that ends an episode is counted; the reset before and the record after are not).
Counts count_allocations(Trainer& t, int warmup, int steps) {
  t.run(warmup);
  Counts c;
  while (c.steps < steps) {
    t.begin_episode();
    bool ended = false;
    while (!ended && c.steps < steps) {
      const std::int64_t u0 = t.updates();
      const AllocationWatch watch;
      ended = t.step();
      c.news += watch.news();
      c.mallocs += watch.mallocs();
      ++c.steps;
      c.updates += t.updates() - u0;
    }
    while (!ended) ended = t.step();
    t.end_episode();
  }
  return c;
}

Config small(const char* preset) {
  Config c = make_preset(preset, "CartPole-v0");
  c.seed = 5;
  c.episodes = 1000;
  c.batch_size = 32;
  c.memory_size = 5000;
  c.hidden_layers = {16};
  c.learning_starts = c.algorithm == Algorithm::dqn ? 40 : 0;
  if (c.target_update_every > 1) c.target_update_every = 50;
  return c;
}

using fisherkit::fisher::GemmBackend;

void expect_no_allocations(const char* preset, GemmBackend backend = GemmBackend::eigen) {
  fisherkit::fisher::set_gemm_backend(backend);
  Trainer t(small(preset));
  const Counts c = count_allocations(t, 5, 1000);
  fisherkit::fisher::set_gemm_backend(GemmBackend::automatic);
  EXPECT_EQ(c.steps, 1000);
  EXPECT_EQ(c.updates, 1000) << "every counted step should have made an update";
  EXPECT_EQ(c.news, 0) << preset << ": operator new calls in 1,000 steps";
  if (kCountsMalloc) {
    if (backend == GemmBackend::eigen)
      EXPECT_EQ(c.mallocs, 0) << preset << ": malloc/calloc/realloc calls in 1,000 steps";
    else
      EXPECT_LE(c.mallocs, c.steps) << preset << ": more than OpenBLAS's work buffers";
  }
}

}  // namespace

// The counters see what they should: a vector and an Eigen vector allocate.
TEST(TrainerAllocations, TheCountersSeeAllocations) {
  const AllocationWatch watch;
  {
    std::vector<int> v(100);
    Eigen::VectorXd e(100);
    v[0] = 1;
    e[0] = 1;
    EXPECT_EQ(v[0] + e[0], 2);
  }
  EXPECT_GT(watch.news(), 0);
  EXPECT_GE(watch.largest_new(), 100 * sizeof(int));
  if (kCountsMalloc) {
    EXPECT_GE(watch.mallocs(), 2);
  }
}

TEST(TrainerAllocations, NgdqnMinresQlpStepsAllocateNothing) {
  expect_no_allocations("ngdqn-minresqlp");
}

TEST(TrainerAllocations, NgdqnCgStepsAllocateNothing) {
  expect_no_allocations("ngdqn-cg");
}

TEST(TrainerAllocations, DqnWithTargetNetworkStepsAllocateNothing) {
  expect_no_allocations("dqn-target");
}

TEST(TrainerAllocations, OnTheBlasMatrixMultiplyOurCodeStillAllocatesNothing) {
  for (const char* preset : {"ngdqn-minresqlp", "ngdqn-cg", "dqn-target"}) {
    SCOPED_TRACE(preset);
    expect_no_allocations(preset, GemmBackend::blas);
  }
}
