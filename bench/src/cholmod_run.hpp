#pragma once
// Internal: CHOLMOD on (β²/n) JᵀJ + d I straight from the explicit Jacobian J.

#include "fisherkit/bench/method_runner.hpp"

namespace fisherkit::bench::detail {

class CholmodRun {
 public:
  MethodRun run(const FisherSystem& system);
};

}  // namespace fisherkit::bench::detail
