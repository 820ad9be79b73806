// bench_fisher: network passes and Fisher operators for the paper's Q-networks.
// Run: bench_fisher [--benchmark_filter=FisherVector] [--benchmark_out=f.json
//      --benchmark_out_format=json]. The argument net indexes the networks in the context.

#include "fisherkit/fisher/vector_tanh.hpp"
#include "fisherkit/solvers/build_info.hpp"
#include "fisherkit/solvers/versions.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace fisherkit::fisher {
std::string bench_network_names();
}

int main(int argc, char** argv) {
  benchmark::AddCustomContext("fisherkit_networks", fisherkit::fisher::bench_network_names());
  benchmark::AddCustomContext("eigen", fisherkit::solvers::eigen_version());
  benchmark::AddCustomContext("fisherkit_fisher", "tanh hidden layers, float64, Eigen GEMM");
  benchmark::AddCustomContext("fisherkit_tanh",
                              std::string(fisherkit::fisher::tanh_implementation()));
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
