#pragma once
// run.json's "build" object, written by bench_inversion and `ngdqn train`. Needs nlohmann-json
// (the fisher library does not), hence a header of its own.

#include "fisherkit/fisher/gemm_backend.hpp"
#include "fisherkit/fisher/vector_tanh.hpp"
#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/build_info.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace fisherkit::fisher {

/// {"native", "isa", "features", "tanh", "gemm", "blas_core"}: a native and a portable build of
/// the same revision, or one build on Eigen's and on the BLAS's matrix multiply
/// (gemm_backend.hpp), give different numbers for the same seed, so a run records which made it.
inline nlohmann::ordered_json build_json() {
  const solvers::BuildInfo b = solvers::build_info();
  return {{"native", b.native},
          {"isa", b.isa},
          {"features", b.features},
          {"tanh", std::string(tanh_implementation())},
          {"gemm", std::string(to_string(gemm_backend()))},
          {"blas_core", solvers::blas_core()}};
}

}  // namespace fisherkit::fisher
