// Benchmarks of every method on logged Fisher systems, timed as the inversion study times them
// (from (net, θ, S, g, d) to x, including what each method builds), with the study's metrics
// against the exact eigendecomposition step as counters.
#include "fisher_log_benchmarks.hpp"

#include <fisherkit/bench/method.hpp>
#include <fisherkit/bench/method_runner.hpp>
#include <fisherkit/bench/reference_step.hpp>
#include <fisherkit/bench/step_metrics.hpp>
#include <fisherkit/fisher/fisher_log.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace fisherkit::bench {

namespace {

// One logged system with everything a benchmark needs, shared by the methods' benchmarks.
struct LoggedSystem {
  std::shared_ptr<const fisher::FisherLogReader> log;
  fisher::Snapshot snapshot;
  std::int64_t index = 0;
  ReferenceStep reference;

  FisherSystem system() const {
    return {log->network(),   snapshot.theta,     snapshot.states, snapshot.grad,
            snapshot.damping, log->header().beta, snapshot.update, snapshot.episode};
  }
};

void run_logged(benchmark::State& state, Method method, std::shared_ptr<const LoggedSystem> ls) {
  const FisherSystem system = ls->system();
  MethodRunner runner;  // the comparison's defaults: rtol 1e-4, maxit 50 (the ngdqn-cg preset)
  runner.run(method, system);  // CHOLMOD's symbolic analysis happens here, outside the timing
  MethodRun run;
  for (auto _ : state) {
    run = runner.run(method, system);
    benchmark::DoNotOptimize(run.result.x.data());
    benchmark::ClobberMemory();
  }
  if (!run.result.ok()) {
    state.SkipWithError(("solve failed: " + run.result.message).c_str());
    return;
  }
  const Eigen::VectorXd& x = run.result.x;
  state.counters["iterations"] = run.result.stats.iterations;
  state.counters["operator_applications"] =
      static_cast<double>(run.result.stats.operator_applications);
  state.counters["relative_residual"] =
      relative_residual(ls->reference.fisher, system.damping, x, system.grad);
  state.counters["step_norm"] = x.norm();
  state.counters["exact_step_norm"] = ls->reference.x.norm();
  state.counters["angle_to_exact"] = angle_between(ls->reference.x, x);
  state.counters["p"] = static_cast<double>(system.net.num_params());
  state.counters["n"] = static_cast<double>(system.states.rows());
  state.counters["damping"] = system.damping;
  state.counters["lambda_max"] = ls->reference.lambda_max;
  state.counters["update"] = static_cast<double>(system.update);
}

bool parse_indices(const std::string& text, std::vector<std::int64_t>& out) {
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const long long v = std::stoll(item, &used);
      if (used != item.size() || v < 0) return false;
      out.push_back(v);
    } catch (const std::exception&) {
      return false;
    }
  }
  return !out.empty();
}

}  // namespace

bool register_fisher_log_benchmarks(int* argc, char** argv) {
  std::string path, list;
  bool have_log = false, have_list = false;
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string a = argv[i];
    auto take = [&](const char* name, std::string& value, bool& seen) {
      const std::string eq = std::string(name) + "=";
      if (a == name) {
        if (i + 1 >= *argc) {
          std::fprintf(stderr, "bench_solvers: %s needs a value\n", name);
          return -1;
        }
        value = argv[++i];
        seen = true;
        return 1;
      }
      if (a.rfind(eq, 0) == 0) {
        value = a.substr(eq.size());
        seen = true;
        return 1;
      }
      return 0;
    };
    int r = take("--fisher-log", path, have_log);
    if (r == 0) r = take("--snapshots", list, have_list);
    if (r < 0) return false;
    if (r == 0) argv[kept++] = argv[i];
  }
  *argc = kept;
  argv[kept] = nullptr;
  if (!have_log) {
    if (have_list) {
      std::fprintf(stderr, "bench_solvers: --snapshots needs --fisher-log\n");
      return false;
    }
    return true;
  }

  std::shared_ptr<const fisher::FisherLogReader> log;
  try {
    log = std::make_shared<const fisher::FisherLogReader>(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_solvers: --fisher-log: %s\n", e.what());
    return false;
  }
  const std::int64_t count = log->count();
  std::vector<std::int64_t> indices;
  if (have_list) {
    if (!parse_indices(list, indices)) {
      std::fprintf(
          stderr, "bench_solvers: --snapshots expects non-negative integers like 0,5,9, got '%s'\n",
          list.c_str());
      return false;
    }
  } else if (count > 0) {
    indices = {0, count / 2, count - 1};
    indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  }
  for (std::int64_t i : indices) {
    if (i >= count) {
      std::fprintf(stderr, "bench_solvers: --snapshots: %s holds %lld snapshots, no index %lld\n",
                   path.c_str(), static_cast<long long>(count), static_cast<long long>(i));
      return false;
    }
  }
  if (indices.empty()) {
    std::fprintf(stderr, "bench_solvers: --fisher-log: %s holds no snapshots\n", path.c_str());
    return false;
  }
  for (std::int64_t i : indices) {
    auto ls = std::make_shared<LoggedSystem>();
    ls->log = log;
    ls->snapshot = log->read(i);
    ls->index = i;
    ls->reference = reference_step(ls->system());
    for (Method m : study_methods()) {
      const std::string name =
          "fisher_log/" + std::string(to_string(m)) + "/snapshot:" + std::to_string(i);
      benchmark::RegisterBenchmark(name.c_str(), run_logged, m,
                                   std::shared_ptr<const LoggedSystem>(ls))
          ->Unit(benchmark::kMillisecond);
    }
  }
  return true;
}

}  // namespace fisherkit::bench
