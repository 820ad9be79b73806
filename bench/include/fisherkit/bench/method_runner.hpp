#pragma once
// Solving one update's system by one method, timed the study's way: from the system's
// ingredients (net, θ, S, g, d) to the step x, including what the method builds (see
// inversion_study.hpp, "Timing"). Used by the study and by bench_solvers --fisher-log.

#include "fisherkit/bench/fisher_system.hpp"
#include "fisherkit/bench/method.hpp"

#include <fisherkit/solvers/solve_method.hpp>
#include <fisherkit/solvers/solve_result.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <string_view>

namespace fisherkit::bench {

struct MethodRun {
  solvers::SolveResult result;
  double seconds = 0;  ///< wall time including what the method builds
};

/// Keeps one object per method across updates (its workspaces and CHOLMOD's symbolic analysis
/// of J's pattern, which is dense and fixed for a network and batch size).
class MethodRunner {
 public:
  explicit MethodRunner(solvers::KrylovSettings krylov = {});
  ~MethodRunner();
  MethodRunner(MethodRunner&&) noexcept;
  MethodRunner& operator=(MethodRunner&&) noexcept;

  MethodRun run(Method method, const FisherSystem& system);
  const solvers::KrylovSettings& krylov() const { return krylov_; }

 private:
  solvers::KrylovSettings krylov_;
  std::map<std::string_view, std::unique_ptr<solvers::SolveMethod>> built_;
};

namespace detail {

class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace detail
}  // namespace fisherkit::bench
