// LunarLander-specific cases of bench_envs (the generic EnvStep/EnvStepInto cases in main.cpp run
// every registered id with random actions, whose episodes mostly crash within ~100 steps):
// - LunarLander/Heuristic*: steps/s under Gym's heuristic controller, i.e. long flights that end
//   in a landing with leg contacts and a sleeping island, the regime of a trained agent;
// - LunarLander/Reset: building a world (terrain, lander, legs) plus its first physics step.
// Counters: steps_per_second (or resets_per_second), episodes, mean_return.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "fisherkit/envs/lunar_lander.hpp"
#include "fisherkit/envs/lunar_lander_heuristic.hpp"

namespace {

using fisherkit::envs::LunarLander;
using fisherkit::envs::StepResult;

void heuristic_steps(benchmark::State& state, bool continuous) {
  LunarLander env({.continuous = continuous});
  std::uint64_t seed = 0;
  std::vector<float> obs = env.reset(seed);
  StepResult r;
  std::int64_t steps = 0, episodes = 0;
  double total_return = 0;
  try {
    for (auto _ : state) {
      if (continuous) {
        env.step_into(fisherkit::envs::lunar_heuristic_continuous(obs), r);
      } else {
        env.step_into(fisherkit::envs::lunar_heuristic_discrete(obs), r);
      }
      benchmark::DoNotOptimize(r.obs.data());
      total_return += r.reward;
      ++steps;
      if (r.terminated || r.truncated) {
        obs = env.reset(++seed);
        ++episodes;
      } else {
        obs.assign(r.obs.begin(), r.obs.end());
      }
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.counters["steps_per_second"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["episodes"] = static_cast<double>(episodes);
  if (episodes > 0) state.counters["mean_return"] = total_return / static_cast<double>(episodes);
  state.SetItemsProcessed(steps);
}

void BM_LunarLanderHeuristicDiscrete(benchmark::State& state) {
  heuristic_steps(state, false);
}
void BM_LunarLanderHeuristicContinuous(benchmark::State& state) {
  heuristic_steps(state, true);
}

void BM_LunarLanderReset(benchmark::State& state) {
  LunarLander env;
  std::uint64_t seed = 0;
  std::int64_t resets = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(env.reset(seed++).data());
    ++resets;
  }
  state.counters["resets_per_second"] =
      benchmark::Counter(static_cast<double>(resets), benchmark::Counter::kIsRate);
  state.SetItemsProcessed(resets);
}

BENCHMARK(BM_LunarLanderHeuristicDiscrete)->Name("LunarLander/HeuristicDiscrete");
BENCHMARK(BM_LunarLanderHeuristicContinuous)->Name("LunarLander/HeuristicContinuous");
BENCHMARK(BM_LunarLanderReset)->Name("LunarLander/Reset");

}  // namespace
