#pragma once
// Deterministic snapshots for the Fisher log tests, and a scratch directory per test process.

#include "fisherkit/fisher/fisher_log.hpp"
#include "fisherkit/fisher/td_loss.hpp"

#include "network_cases.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace fisherkit::fisher::testing {

inline FisherLogHeader test_header() {
  FisherLogHeader h;
  h.spec = {{4, 16, 3}, Activation::tanh};
  h.beta = 1.0;
  h.env = "CartPole-v0";
  h.seed = 0xfeedbeefcafe1234ULL;
  return h;
}

/// Snapshot `index` of a synthetic run: everything follows from the index, so a reader can
/// check any snapshot without the writer. Odd indices carry a solve record.
inline Snapshot make_snapshot(const Mlp& net, std::int64_t index, Eigen::Index n = 32) {
  std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(index));
  Snapshot s;
  s.theta = random_params(net, rng);
  s.states = random_matrix(n, net.inputs(), rng);
  s.actions.resize(n);
  std::uniform_int_distribution<int> pick(0, net.outputs() - 1);
  for (Eigen::Index j = 0; j < n; ++j) s.actions[j] = pick(rng);
  s.targets = random_vector(n, rng);
  TdLossWorkspace ws;
  s.grad.resize(net.num_params());
  td_loss_and_gradient(net, s.theta, s.states, s.actions, s.targets, s.grad, ws);
  s.damping = 6.0 / (1.0 + static_cast<double>(index));
  s.learning_rate = 0.01 * std::pow(0.99993, static_cast<double>(index));
  s.update = 10 * index;
  s.episode = index / 3;
  if (index % 2 == 1) {
    SolveRecord r;
    r.x = random_vector(net.num_params(), rng);
    r.solver = "minres_qlp";
    r.status = solvers::Status::max_iterations;
    r.message = "reached 30 iterations";
    r.stats.iterations = 30;
    r.stats.minres_iterations = 0;
    r.stats.qlp_iterations = 30;
    r.stats.operator_applications = 31;
    r.stats.rnorm = 1e-3;
    r.stats.arnorm = 2e-4;
    r.stats.xnorm = 0.17;
    r.stats.anorm = 80.5;
    r.stats.acond = 13.25;
    r.stats.true_residual_norm = 1.5e-3;
    r.stats.seconds = 0.004;
    s.solve = r;
  }
  return s;
}

inline void expect_same_snapshot(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.targets, b.targets);
  EXPECT_EQ(a.grad, b.grad);
  EXPECT_EQ(a.damping, b.damping);
  EXPECT_EQ(a.learning_rate, b.learning_rate);
  EXPECT_EQ(a.update, b.update);
  EXPECT_EQ(a.episode, b.episode);
  ASSERT_EQ(a.solve.has_value(), b.solve.has_value());
  if (!a.solve) return;
  const SolveRecord& x = *a.solve;
  const SolveRecord& y = *b.solve;
  EXPECT_EQ(x.x, y.x);
  EXPECT_EQ(x.solver, y.solver);
  EXPECT_EQ(x.status, y.status);
  EXPECT_EQ(x.message, y.message);
  EXPECT_EQ(x.stats.iterations, y.stats.iterations);
  EXPECT_EQ(x.stats.minres_iterations, y.stats.minres_iterations);
  EXPECT_EQ(x.stats.qlp_iterations, y.stats.qlp_iterations);
  EXPECT_EQ(x.stats.operator_applications, y.stats.operator_applications);
  EXPECT_EQ(x.stats.rnorm, y.stats.rnorm);
  EXPECT_EQ(x.stats.arnorm, y.stats.arnorm);
  EXPECT_EQ(x.stats.xnorm, y.stats.xnorm);
  EXPECT_EQ(x.stats.anorm, y.stats.anorm);
  EXPECT_EQ(x.stats.acond, y.stats.acond);
  EXPECT_EQ(x.stats.true_residual_norm, y.stats.true_residual_norm);
  EXPECT_EQ(x.stats.seconds, y.stats.seconds);
}

}  // namespace fisherkit::fisher::testing
