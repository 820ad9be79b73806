#pragma once
// Internal: CHOLMOD on (β²/n) JᵀJ + d I straight from the explicit Jacobian J, its symbolic
// analysis done on the first update and reused by every later one (J's pattern is dense and
// fixed for a network and batch size).

#include "fisherkit/bench/method_runner.hpp"

#include <fisherkit/solvers/cholmod_cholesky.hpp>

#include <optional>

namespace fisherkit::bench::detail {

class CholmodRun {
 public:
  MethodRun run(const FisherSystem& system);

 private:
  std::optional<solvers::CholmodCholesky> chol_;
};

}  // namespace fisherkit::bench::detail
