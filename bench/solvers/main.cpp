// bench_solvers: Google Benchmark main with the numerical library versions in the JSON context.
#include "fisher_log_benchmarks.hpp"
#include "fisherkit/bench/run_info.hpp"
#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/build_info.hpp"
#include "fisherkit/solvers/versions.hpp"
#include "system_benchmarks.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace {

// Removes --threads N (or --threads=N) from argv and sets the BLAS thread count for every
// benchmark (default 1, see blas.hpp). Prints a message and returns false on a bad value.
bool take_threads_option(int* argc, char** argv) {
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string a = argv[i];
    std::string value;
    if (a == "--threads") {
      if (i + 1 >= *argc) {
        std::fprintf(stderr, "bench_solvers: --threads needs a value\n");
        return false;
      }
      value = argv[++i];
    } else if (a.rfind("--threads=", 0) == 0) {
      value = a.substr(10);
    } else {
      argv[kept++] = argv[i];
      continue;
    }
    const auto& range = fisherkit::solvers::BlasSettings::threads_range;
    try {
      std::size_t used = 0;
      const int threads = std::stoi(value, &used);
      if (used != value.size() || !range.contains(threads)) throw std::invalid_argument(value);
      fisherkit::solvers::set_blas_threads(threads);
    } catch (const std::exception&) {
      std::fprintf(stderr, "bench_solvers: --threads must be an integer %s, not '%s'\n",
                   range.describe().c_str(), value.c_str());
      return false;
    }
  }
  *argc = kept;
  argv[kept] = nullptr;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (!take_threads_option(&argc, argv)) return 2;
  benchmark::AddCustomContext("eigen_version", fisherkit::solvers::eigen_version());
  benchmark::AddCustomContext("cholmod_version", fisherkit::solvers::cholmod_version());
  benchmark::AddCustomContext("suitesparse_version", fisherkit::solvers::suitesparse_version());
  benchmark::AddCustomContext("blas", fisherkit::solvers::blas_version());
  benchmark::AddCustomContext("blas_threads", std::to_string(fisherkit::solvers::blas_threads()));
  benchmark::AddCustomContext("krylov_blas",
                              "none: the Krylov solvers' vector work is fused loops, "
                              "the Fisher operator is Eigen GEMV");
  benchmark::AddCustomContext("git_revision", fisherkit::bench::build_git_revision());
  const fisherkit::solvers::BuildInfo build = fisherkit::solvers::build_info();
  benchmark::AddCustomContext("fisherkit_build", build.native ? "native" : "portable");
  benchmark::AddCustomContext("fisherkit_isa", build.isa);
  benchmark::AddCustomContext("fisherkit_isa_features", build.features);
  benchmark::AddCustomContext("hdf5_version",
                              fisherkit::bench::library_versions()["hdf5"].get<std::string>());
  // --fisher-log FILE.h5 [--snapshots 0,5,9]: the solvers on operators logged from training.
  if (!fisherkit::bench::register_fisher_log_benchmarks(&argc, argv)) return 2;
  // --system DIR [--system-rtol R]: the methods on a Matrix Market system (A.mtx, b.mtx).
  if (!fisherkit::bench::register_system_benchmarks(&argc, argv)) return 2;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
