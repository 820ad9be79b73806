#pragma once
// Internal: the exact methods that work from one explicit input. What they keep across solves is
// the storage their callable captures (a factor, an inverse), reused when the size repeats.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_method.hpp"

#include <utility>

namespace fisherkit::solvers::detail {

/// solve_from(source, b, d) -> SolveResult (it may be a mutable lambda); the whole call is timed,
/// building included.
template <class SolveFrom>
class ExactMethod final : public SolveMethod {
 public:
  ExactMethod(const MethodInfo& info, SolveFrom f) : SolveMethod(info), f_(std::move(f)) {}
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    const Stopwatch clock;
    choose_input(system);
    result = f_(system, b, damping);
    result.stats.seconds = clock.seconds();
  }

 private:
  SolveFrom f_;
};

template <class SolveFrom>
std::unique_ptr<SolveMethod> make_exact(const MethodInfo& info, SolveFrom f) {
  return std::make_unique<ExactMethod<SolveFrom>>(info, std::move(f));
}

}  // namespace fisherkit::solvers::detail
