// bench_envs: environment steps per second on one thread, per registered environment (reset
// when an episode ends, as a training loop does). Counters: steps_per_second (rate) and
// episodes. Run: bench_envs [--benchmark_filter=CartPole] [--benchmark_min_time=1].

#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "fisherkit/envs/acrobot.hpp"
#include "fisherkit/envs/cartpole.hpp"
#include "fisherkit/envs/env.hpp"
#include "fisherkit/solvers/build_info.hpp"

namespace {

using namespace fisherkit::envs;

/// A cheap action stream (xorshift64), so the branch predictor cannot learn the actions.
struct ActionStream {
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  int next(int n) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return static_cast<int>(x % static_cast<std::uint64_t>(n));
  }
};

void report(benchmark::State& state, std::int64_t steps, std::int64_t episodes) {
  state.counters["steps_per_second"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["episodes"] = static_cast<double>(episodes);
  state.SetItemsProcessed(steps);
}

/// Through the Env interface with step_into (no allocation per step).
void BM_EnvStepInto(benchmark::State& state, const std::string& id) {
  const auto env = make(id);
  env->reset(0);
  StepResult r;
  ActionStream actions;
  const int n = env->num_actions();
  std::vector<double> continuous;
  if (n == 0) {
    const BoxBounds b = env->action_bounds().value();
    for (std::size_t i = 0; i < b.low.size(); ++i)
      continuous.push_back(0.5 * (b.low[i] + b.high[i]));
  }
  std::int64_t steps = 0, episodes = 0;
  try {
    for (auto _ : state) {
      if (n > 0) {
        env->step_into(actions.next(n), r);
      } else {
        env->step_into(continuous, r);
      }
      benchmark::DoNotOptimize(r.obs.data());
      ++steps;
      if (r.terminated || r.truncated) {
        env->reset();
        ++episodes;
      }
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  report(state, steps, episodes);
}

/// Through the Env interface with step(), which returns a freshly allocated observation.
void BM_EnvStep(benchmark::State& state, const std::string& id) {
  const auto env = make(id);
  if (env->num_actions() == 0) {
    state.SkipWithError("discrete environments only");
    return;
  }
  env->reset(0);
  ActionStream actions;
  std::int64_t steps = 0, episodes = 0;
  for (auto _ : state) {
    const StepResult r = env->step(actions.next(env->num_actions()));
    benchmark::DoNotOptimize(r.obs.data());
    ++steps;
    if (r.terminated || r.truncated) {
      env->reset();
      ++episodes;
    }
  }
  report(state, steps, episodes);
}

/// The dynamics alone (the static advance() of the concrete classes), restarting from a fixed
/// state when terminated.
template <class E>
void BM_Advance(benchmark::State& state) {
  const typename E::State start = {0.01, -0.02, 0.03, 0.04};
  typename E::State s = start;
  ActionStream actions;
  const int n = E().num_actions();
  std::int64_t steps = 0, episodes = 0;
  for (auto _ : state) {
    const bool terminated = E::advance(s, actions.next(n));
    benchmark::DoNotOptimize(s.data());
    ++steps;
    if (terminated) {
      s = start;
      ++episodes;
    }
  }
  report(state, steps, episodes);
}

}  // namespace

int main(int argc, char** argv) {
  for (const std::string& id : registered_ids()) {
    benchmark::RegisterBenchmark(("EnvStepInto/" + id).c_str(), BM_EnvStepInto, id);
    benchmark::RegisterBenchmark(("EnvStep/" + id).c_str(), BM_EnvStep, id);
  }
  benchmark::RegisterBenchmark("Advance/CartPole", BM_Advance<CartPole>);
  benchmark::RegisterBenchmark("Advance/Acrobot", BM_Advance<Acrobot>);
  benchmark::AddCustomContext("fisherkit_envs",
                              "gym 0.26.2 semantics, float64 state, libm pow/sin/cos");
  const fisherkit::solvers::BuildInfo build = fisherkit::solvers::build_info();
  benchmark::AddCustomContext("fisherkit_build", build.native ? "native" : "portable");
  benchmark::AddCustomContext("fisherkit_isa", build.isa);
  benchmark::AddCustomContext("fisherkit_isa_features", build.features);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
