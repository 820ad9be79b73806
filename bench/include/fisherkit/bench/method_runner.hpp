#pragma once
// Solving one update's system by one method, timed the study's way: from the system's
// ingredients (net, θ, S, g, d) to the step x, including what the method builds (see
// inversion_study.hpp, "Timing"). Used by the study and by bench_solvers --fisher-log.

#include "fisherkit/bench/fisher_system.hpp"
#include "fisherkit/bench/method.hpp"

#include <fisherkit/solvers/solve_result.hpp>

#include <chrono>
#include <memory>

namespace fisherkit::bench {

struct MethodRun {
  solvers::SolveResult result;
  double seconds = 0;  ///< wall time including what the method builds
};

/// Krylov settings of the comparison (the agent's solver_rtol and solver_maxit).
struct KrylovSettings {
  double rtol = 1e-4;
  int maxit = 50;
};

/// Keeps what a method may reuse across updates: CHOLMOD's symbolic analysis of J's pattern
/// (dense but fixed for a network and batch size; redone if the shape changes).
class MethodRunner {
 public:
  explicit MethodRunner(KrylovSettings krylov = {});
  ~MethodRunner();
  MethodRunner(MethodRunner&&) noexcept;
  MethodRunner& operator=(MethodRunner&&) noexcept;

  MethodRun run(Method method, const FisherSystem& system);
  const KrylovSettings& krylov() const { return krylov_; }

 private:
  struct Cholmod;
  KrylovSettings krylov_;
  std::unique_ptr<Cholmod> cholmod_;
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

MethodRun run_minres_qlp(const FisherSystem& system, const KrylovSettings& krylov);
MethodRun run_cg(const FisherSystem& system, const KrylovSettings& krylov);
MethodRun run_gauss_jordan(const FisherSystem& system);
MethodRun run_cholesky(const FisherSystem& system);
MethodRun run_woodbury(const FisherSystem& system);

}  // namespace detail
}  // namespace fisherkit::bench
