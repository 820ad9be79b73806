// Cost as the work grows: F v, the CG step, the Woodbury step and the dense Cholesky step on
// 8-w-w-4 tanh networks, w from 16 to 384 (p = w² + 14w + 4: 484 to 152,836), at batch n = 32, 128
// and 512. Arguments {w, n}; counters p and m = n·k (rows of J). `bench/peers/scaling.py` fits
// the exponent of time against p per method and draws the log-log figure.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/fisher_source.hpp"
#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include <benchmark/benchmark.h>

#include <random>

namespace fisherkit::fisher {
namespace {

struct ScalingProblem {
  Mlp net;
  Vector theta, v;
  Matrix states;

  ScalingProblem(int width, Eigen::Index n) : net({{8, width, width, 4}, Activation::tanh}) {
    std::mt19937_64 rng(42);
    theta = net.init_params(rng);
    std::normal_distribution<double> dist(0.0, 1.0);
    states = Matrix::NullaryExpr(n, net.inputs(), [&] { return dist(rng); });
    v = Vector::NullaryExpr(net.num_params(), [&] { return dist(rng); });
  }
};

void counters(benchmark::State& state, const ScalingProblem& p) {
  state.counters["p"] = static_cast<double>(p.net.num_params());
  state.counters["m"] = static_cast<double>(p.states.rows() * p.net.outputs());
}

void BM_ScalingFisherVector(benchmark::State& state) {
  const ScalingProblem p(static_cast<int>(state.range(0)), state.range(1));
  const FisherOperator f(p.net, p.theta, p.states);
  Vector y(f.size());
  for (auto _ : state) {
    f.apply(p.v, y);
    benchmark::DoNotOptimize(y.data());
  }
  counters(state, p);
}

// A whole step from (θ, S, g, d = 6), forward pass included, as BM_Step in bench_fisher.cpp.
void BM_ScalingStep(benchmark::State& state, const char* method_name) {
  const ScalingProblem p(static_cast<int>(state.range(0)), state.range(1));
  solvers::MethodSettings settings;
  settings.rtol = 1e-4;
  settings.maxit = 50;
  settings.verify_at_exit = false;
  const auto method = solvers::method(method_name).make(settings);
  solvers::SolveResult result;
  // As the agent's update takes it: one forward pass per step into a workspace that lives
  // across steps, F on that pass, a fresh source over it, the method (and its storage) reused.
  MlpWorkspace forward;
  for (auto _ : state) {
    p.net.forward(p.theta, p.states, forward);
    const FisherOperator f(p.net, p.theta, forward);
    FisherSource source(f);
    method->solve(source, p.v, 6.0, result);
    benchmark::DoNotOptimize(result.x.data());
  }
  if (!result.ok()) state.SkipWithError(("solve failed: " + result.message).c_str());
  state.counters["iterations"] = result.stats.iterations;
  counters(state, p);
}

void matrix_free_grid(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "n"});
  for (int n : {32, 128, 512})
    for (int w : {16, 32, 64, 128, 256, 384}) b->Args({w, n});
  b->Unit(benchmark::kMillisecond);
}

// The explicit p × p F stops at w = 64 (p = 4,996): at w = 128 it would be 2.6 GB and a Cholesky
// of 2·10¹² flops.
void dense_grid(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "n"});
  for (int w : {16, 24, 32, 48, 64}) b->Args({w, 128});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_ScalingFisherVector)->Apply(matrix_free_grid);
BENCHMARK_CAPTURE(BM_ScalingStep, cg, "cg")->Apply(matrix_free_grid);
BENCHMARK_CAPTURE(BM_ScalingStep, woodbury, "woodbury")->Apply(matrix_free_grid);
BENCHMARK_CAPTURE(BM_ScalingStep, cholesky, "cholesky")->Apply(dense_grid);

}  // namespace
}  // namespace fisherkit::fisher
