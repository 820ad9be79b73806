#pragma once
// The inner solve of a natural-gradient update, (F + d I) x = g, by any registered method
// (solvers/method_registry.hpp), keeping the method object — its workspaces and CHOLMOD's
// symbolic analysis — across updates so the training loop does not reallocate.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/solvers/solve_method.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace fisherkit::agent {

struct NaturalGradientSolverOptions {
  std::string method = "minres-qlp";  ///< a registered method (solvers::method_names())
  /// The Krylov methods' tolerance and cap. Pascanu's MinresQLP and Desjardins' LinCG both start
  /// from x = 0 and skip the exit check: the step is used whatever the final status.
  solvers::KrylovSettings krylov{1e-4, 30};
};

class NaturalGradientSolver {
 public:
  /// Throws std::invalid_argument for an unknown method or out-of-range Krylov settings.
  explicit NaturalGradientSolver(NaturalGradientSolverOptions options);
  ~NaturalGradientSolver();
  NaturalGradientSolver(NaturalGradientSolver&&) noexcept;
  NaturalGradientSolver& operator=(NaturalGradientSolver&&) noexcept;

  /// Solves (F + d I) x = g into result (its storage reused). Iterative methods start at x = 0
  /// every time (ngdqn.md §3: no warm start); the others form what they need from F: the
  /// explicit matrix (cholesky, gauss-jordan), J (cholmod), the layer-wise Gram (woodbury) or the
  /// K-FAC layer factors (kfac); the -jacobi methods also take F's diagonal.
  void solve(const fisher::FisherOperator& fisher, const Eigen::VectorXd& g, double damping,
             solvers::SolveResult& result);
  /// The same for the gradient g = Jᵀ vec(W) of a loss with output weights W (batch × outputs,
  /// fisher::TdLossWorkspace::output_weights): the exact low-rank method (woodbury) then steps
  /// from W without a product J g; every other method solves exactly as above.
  void solve(const fisher::FisherOperator& fisher, const Eigen::VectorXd& g,
             const Eigen::MatrixXd& output_weights, double damping, solvers::SolveResult& result);

  /// A matrix-free product y = F v of size n (the Krylov methods need nothing else).
  using Product = std::function<void(solvers::ConstVectorRef v, solvers::VectorRef y)>;
  /// True for the methods that need only products (minres-qlp, cg).
  bool matrix_free() const;
  /// The matrix-free methods on a product alone; std::invalid_argument for the others.
  /// solve(fisher, …) of a matrix-free method is exactly this with fisher.apply.
  void solve(Eigen::Index n, const Product& product, const Eigen::VectorXd& g, double damping,
             solvers::SolveResult& result);

  const std::string& method() const { return options_.method; }
  const NaturalGradientSolverOptions& options() const { return options_; }

 private:
  NaturalGradientSolverOptions options_;
  std::unique_ptr<solvers::SolveMethod> method_;
  Eigen::VectorXd cotangent_;  // the output weights in J's row order, storage kept
};

}  // namespace fisherkit::agent
