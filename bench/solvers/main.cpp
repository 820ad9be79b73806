// bench_solvers: Google Benchmark main with the numerical library versions in the JSON context.
#include "fisher_log_benchmarks.hpp"
#include "fisherkit/bench/run_info.hpp"
#include "fisherkit/solvers/build_info.hpp"
#include "fisherkit/solvers/versions.hpp"
#include "system_benchmarks.hpp"

#include <benchmark/benchmark.h>
#include <dlfcn.h>

#include <string>

namespace {

// The BLAS in use, if it is OpenBLAS (CHOLMOD links the system BLAS; Eigen's kernels and the
// Krylov solvers use none). Looked up at run time so this binary needs no direct BLAS link.
std::string blas_description() {
  using Config = char* (*)();
  if (auto* f = reinterpret_cast<Config>(dlsym(RTLD_DEFAULT, "openblas_get_config")))
    return std::string("OpenBLAS ") + f();
  return "none loaded (Eigen kernels only; EIGEN_USE_BLAS not defined)";
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("eigen_version", fisherkit::solvers::eigen_version());
  benchmark::AddCustomContext("cholmod_version", fisherkit::solvers::cholmod_version());
  benchmark::AddCustomContext("suitesparse_version", fisherkit::solvers::suitesparse_version());
  benchmark::AddCustomContext("blas", blas_description());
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
