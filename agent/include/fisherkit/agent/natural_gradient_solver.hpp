#pragma once
// The inner solve of a natural-gradient update, (F + d I) x = g, by any of the study's methods,
// keeping each method's workspace across updates so the training loop does not reallocate.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <memory>
#include <string>
#include <string_view>

namespace fisherkit::agent {

struct NaturalGradientSolverOptions {
  std::string method = "minres-qlp";  ///< minres-qlp, cg, cholesky, gauss-jordan, cholmod, woodbury
  double rtol = 1e-4;                 ///< Krylov methods' relative tolerance
  int maxit = 30;                     ///< Krylov methods' iteration cap
};

class NaturalGradientSolver {
 public:
  /// Throws std::invalid_argument for an unknown method or out-of-range tolerance or cap.
  explicit NaturalGradientSolver(NaturalGradientSolverOptions options);
  ~NaturalGradientSolver();
  NaturalGradientSolver(NaturalGradientSolver&&) noexcept;
  NaturalGradientSolver& operator=(NaturalGradientSolver&&) noexcept;

  /// Solves (F + d I) x = g into result (its storage reused). Iterative methods start at x = 0
  /// every time (ngdqn.md §3: no warm start); exact methods form what they need from F: the
  /// explicit matrix (cholesky, gauss-jordan), J (cholmod) or the layer-wise Gram (woodbury).
  void solve(const fisher::FisherOperator& fisher, const Eigen::VectorXd& g, double damping,
             solvers::SolveResult& result);

  const std::string& method() const { return options_.method; }
  const NaturalGradientSolverOptions& options() const { return options_; }

 private:
  struct Impl;
  NaturalGradientSolverOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fisherkit::agent
