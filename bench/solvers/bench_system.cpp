// Every method that runs on one Matrix Market system (its products, A or its diagonal), timed per
// solve (nothing is rebuilt between solves but what the method itself rebuilds).
#include "system_benchmarks.hpp"

#include <fisherkit/solvers/matrix_market.hpp>
#include <fisherkit/solvers/method_registry.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace fisherkit::bench {

namespace {

struct LoadedSystem {
  solvers::Matrix a;
  solvers::Vector b;
};

void run_system(benchmark::State& state, const solvers::MethodInfo* method,
                std::shared_ptr<const LoadedSystem> ls, double rtol) {
  solvers::MethodSettings settings;
  settings.rtol = rtol;
  const auto solver = method->make(settings);
  solvers::MatrixSystem system(ls->a);
  solvers::SolveResult result;
  for (auto _ : state) {
    solver->solve(system, ls->b, 0.0, result);
    benchmark::DoNotOptimize(result.x.data());
    benchmark::ClobberMemory();
  }
  if (!result.ok()) {
    state.SkipWithError(("solve failed: " + result.message).c_str());
    return;
  }
  state.counters["iterations"] = result.stats.iterations;
  state.counters["operator_applications"] = static_cast<double>(result.stats.operator_applications);
  state.counters["relative_residual"] = (ls->b - ls->a * result.x).norm() / ls->b.norm();
  state.counters["n"] = static_cast<double>(ls->a.rows());
  state.counters["rtol"] = rtol;
}

// 1: taken (and removed), 0: not this option, −1: the option without its value.
int take_option(int argc, char** argv, int& i, const char* name, std::string& value) {
  const std::string a = argv[i];
  const std::string eq = std::string(name) + "=";
  if (a == name) {
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_solvers: %s needs a value\n", name);
      return -1;
    }
    value = argv[++i];
    return 1;
  }
  if (a.rfind(eq, 0) == 0) {
    value = a.substr(eq.size());
    return 1;
  }
  return 0;
}

}  // namespace

bool register_system_benchmarks(int* argc, char** argv) {
  std::string folder, rtol_text;
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    int r = take_option(*argc, argv, i, "--system", folder);
    if (r == 0) r = take_option(*argc, argv, i, "--system-rtol", rtol_text);
    if (r < 0) return false;
    if (r == 0) argv[kept++] = argv[i];
  }
  *argc = kept;
  argv[kept] = nullptr;
  if (folder.empty()) {
    if (!rtol_text.empty()) {
      std::fprintf(stderr, "bench_solvers: --system-rtol needs --system\n");
      return false;
    }
    return true;
  }
  double rtol = 1e-6;
  if (!rtol_text.empty()) {
    std::size_t used = 0;
    try {
      rtol = std::stod(rtol_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != rtol_text.size() || !(rtol > 0 && rtol < 1)) {
      std::fprintf(stderr, "bench_solvers: --system-rtol must be a number in (0, 1), got '%s'\n",
                   rtol_text.c_str());
      return false;
    }
  }
  auto ls = std::make_shared<LoadedSystem>();
  const std::filesystem::path dir(folder);
  try {
    ls->a = solvers::read_matrix_market((dir / "A.mtx").string());
    ls->b = solvers::read_matrix_market_vector((dir / "b.mtx").string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_solvers: --system %s: %s\n", folder.c_str(), e.what());
    return false;
  }
  if (ls->a.rows() != ls->a.cols() || ls->b.size() != ls->a.rows()) {
    std::fprintf(stderr, "bench_solvers: --system %s: A is %lld x %lld and b has %lld entries\n",
                 folder.c_str(), static_cast<long long>(ls->a.rows()),
                 static_cast<long long>(ls->a.cols()), static_cast<long long>(ls->b.size()));
    return false;
  }
  if (!ls->a.allFinite() || !ls->b.allFinite()) {
    std::fprintf(stderr, "bench_solvers: --system %s: A or b holds NaN or Inf\n", folder.c_str());
    return false;
  }
  const std::string name = (dir.filename().empty() ? dir.parent_path() : dir).filename().string();
  const solvers::MatrixSystem gives(ls->a);  // what the system offers a method
  for (const solvers::MethodInfo* m : solvers::methods()) {
    // The system carries its own damping (d = 0 here), so methods that need d > 0 do not apply.
    if (!m->runs_on(gives)) continue;
    if (m->needs_positive_damping) continue;
    benchmark::RegisterBenchmark(("system/" + name + "/" + std::string(m->name)).c_str(),
                                 run_system, m, std::shared_ptr<const LoadedSystem>(ls), rtol)
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}

}  // namespace fisherkit::bench
