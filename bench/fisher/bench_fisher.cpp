// Costs of the network passes and of the Fisher operators for the paper's three Q-networks
// (4-64-2 CartPole, 6-64-64-3 Acrobot, 8-256-128-4 LunarLander; tanh) at batch n = 32 and 128.
// Arguments: {network index, n}. Counters: params p, rows n·k of J.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/fisher_source.hpp"
#include "fisherkit/fisher/jacobian.hpp"
#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/low_rank_factor.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include <benchmark/benchmark.h>

#include <array>
#include <random>
#include <vector>

namespace fisherkit::fisher {
namespace {

const std::array<std::vector<int>, 3> kNetworks = {
    std::vector<int>{4, 64, 2}, std::vector<int>{6, 64, 64, 3}, std::vector<int>{8, 256, 128, 4}};

struct Problem {
  Mlp net;
  Vector theta, v;
  Matrix states, u;

  Problem(int network, Eigen::Index n) : net({kNetworks.at(network), Activation::tanh}) {
    std::mt19937_64 rng(42);
    theta = net.init_params(rng);
    std::normal_distribution<double> dist(0.0, 1.0);
    states = Matrix::NullaryExpr(n, net.inputs(), [&] { return dist(rng); });
    u = Matrix::NullaryExpr(n, net.outputs(), [&] { return dist(rng); });
    v = Vector::NullaryExpr(net.num_params(), [&] { return dist(rng); });
  }
};

void set_counters(benchmark::State& state, const Problem& p) {
  state.counters["params"] = static_cast<double>(p.net.num_params());
  state.counters["rows"] = static_cast<double>(p.states.rows() * p.net.outputs());
}

std::string network_name(int i) {
  std::string s;
  for (int w : kNetworks.at(i)) {
    if (!s.empty()) s.push_back('-');
    s.append(std::to_string(w));
  }
  return s;
}

void BM_Forward(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  for (auto _ : state) {
    p.net.forward(p.theta, p.states, ws);
    benchmark::DoNotOptimize(ws.output().data());
  }
  set_counters(state, p);
}

// The backward pass alone (the VJP Jᵀ u at a cached forward pass).
void BM_Vjp(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  p.net.forward(p.theta, p.states, ws);
  Vector g(p.net.num_params());
  for (auto _ : state) {
    p.net.vjp(p.theta, p.u, ws, g);
    benchmark::DoNotOptimize(g.data());
  }
  set_counters(state, p);
}

// One forward plus one backward pass: the cost of a gradient, the unit for F v.
void BM_ForwardBackward(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  Vector g(p.net.num_params());
  for (auto _ : state) {
    p.net.forward(p.theta, p.states, ws);
    p.net.vjp(p.theta, p.u, ws, g);
    benchmark::DoNotOptimize(g.data());
  }
  set_counters(state, p);
}

void BM_Jvp(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  p.net.forward(p.theta, p.states, ws);
  Matrix jv;
  for (auto _ : state) {
    p.net.jvp(p.theta, p.v, ws, jv);
    benchmark::DoNotOptimize(jv.data());
  }
  set_counters(state, p);
}

// Matrix-free F v at a fixed (θ, S), as a Krylov solver applies it (forward pass cached).
void BM_FisherVector(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  const FisherOperator f(p.net, p.theta, p.states);
  Vector y(f.size());
  for (auto _ : state) {
    f.apply(p.v, y);
    benchmark::DoNotOptimize(y.data());
  }
  set_counters(state, p);
}

// F v including the forward pass (a fresh (θ, S) every time).
void BM_FisherVectorWithForward(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  FisherOperator f(p.net, p.theta, p.states);
  Vector y(f.size());
  for (auto _ : state) {
    f.refresh();
    f.apply(p.v, y);
    benchmark::DoNotOptimize(y.data());
  }
  set_counters(state, p);
}

void BM_ExplicitJacobian(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  p.net.forward(p.theta, p.states, ws);
  Matrix j;
  for (auto _ : state) {
    output_jacobian(p.net, p.theta, ws, j);
    benchmark::DoNotOptimize(j.data());
  }
  set_counters(state, p);
}

void BM_LayerwiseGram(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  p.net.forward(p.theta, p.states, ws);
  Matrix g;
  for (auto _ : state) {
    jacobian_gram(p.net, p.theta, ws, g);
    benchmark::DoNotOptimize(g.data());
  }
  set_counters(state, p);
}

// The alternative to the layer-wise Gram: form J, then J Jᵀ (a symmetric rank update).
void BM_JacobianThenGram(benchmark::State& state) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  MlpWorkspace ws;
  p.net.forward(p.theta, p.states, ws);
  Matrix j, g;
  for (auto _ : state) {
    output_jacobian(p.net, p.theta, ws, j);
    solvers::DenseFactor(j).gram(g);
    benchmark::DoNotOptimize(g.data());
  }
  set_counters(state, p);
}

// One natural-gradient step (F + d I) x = g from (θ, S, g, d), as the agent's stepper takes it:
// the forward pass, then whatever the method builds (explicit J and F for cholesky, the Gram for
// woodbury, nothing for cg) and the solve. d = 6 and CG at rtol 1e-4, maxit 50: the default
// study's settings.
void BM_Step(benchmark::State& state, const char* method_name) {
  Problem p(static_cast<int>(state.range(0)), state.range(1));
  const Vector g = p.v;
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
    method->solve(source, g, 6.0, result);
    benchmark::DoNotOptimize(result.x.data());
  }
  if (!result.ok()) state.SkipWithError(("solve failed: " + result.message).c_str());
  state.counters["iterations"] = result.stats.iterations;
  set_counters(state, p);
}

void network_grid(benchmark::internal::Benchmark* b) {
  b->ArgNames({"net", "n"});
  for (int net = 0; net < 3; ++net)
    for (int n : {32, 128}) b->Args({net, n});
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_Forward)->Apply(network_grid);
BENCHMARK(BM_Vjp)->Apply(network_grid);
BENCHMARK(BM_ForwardBackward)->Apply(network_grid);
BENCHMARK(BM_Jvp)->Apply(network_grid);
BENCHMARK(BM_FisherVector)->Apply(network_grid);
BENCHMARK(BM_FisherVectorWithForward)->Apply(network_grid);
BENCHMARK(BM_ExplicitJacobian)->Apply(network_grid);
BENCHMARK(BM_LayerwiseGram)->Apply(network_grid);
BENCHMARK(BM_JacobianThenGram)->Apply(network_grid);
BENCHMARK_CAPTURE(BM_Step, cg, "cg")->Apply(network_grid);
BENCHMARK_CAPTURE(BM_Step, woodbury, "woodbury")->Apply(network_grid);
// An explicit p × p F is for the small network only (4,803² doubles and a dense Cholesky of them
// would take seconds per step).
BENCHMARK_CAPTURE(BM_Step, cholesky, "cholesky")
    ->ArgNames({"net", "n"})
    ->Args({0, 32})
    ->Args({0, 128})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

std::string bench_network_names() {
  std::string s;
  for (int i = 0; i < 3; ++i) {
    if (i > 0) s.append(", ");
    s.append(std::to_string(i)).append(": ").append(network_name(i));
  }
  return s;
}

}  // namespace fisherkit::fisher
