#include "fisherkit/agent/natural_gradient_solver.hpp"

#include "fisherkit/fisher/fisher_source.hpp"
#include "fisherkit/solvers/method_registry.hpp"

namespace fisherkit::agent {
namespace {

// The Krylov methods' view of a bare product.
class ProductSource final : public solvers::SystemSource {
 public:
  ProductSource(Eigen::Index n, const NaturalGradientSolver::Product& product)
      : n_(n), product_(&product) {}
  Eigen::Index size() const override { return n_; }
  void apply(solvers::ConstVectorRef x, solvers::VectorRef y) override { (*product_)(x, y); }

 private:
  Eigen::Index n_;
  const NaturalGradientSolver::Product* product_;
};

}  // namespace

NaturalGradientSolver::NaturalGradientSolver(NaturalGradientSolverOptions options)
    : options_(std::move(options)) {
  const solvers::MethodInfo& info = solvers::method(options_.method);
  solvers::validate(options_.krylov);
  method_ = info.make(solvers::MethodSettings::from(options_.krylov));
}

NaturalGradientSolver::~NaturalGradientSolver() = default;
NaturalGradientSolver::NaturalGradientSolver(NaturalGradientSolver&&) noexcept = default;
NaturalGradientSolver& NaturalGradientSolver::operator=(NaturalGradientSolver&&) noexcept = default;

bool NaturalGradientSolver::matrix_free() const {
  return method_->info().matrix_free();
}

void NaturalGradientSolver::solve(Eigen::Index n, const Product& product, const Eigen::VectorXd& g,
                                  double damping, solvers::SolveResult& result) {
  ProductSource source(n, product);
  method_->solve(source, g, damping, result);
}

void NaturalGradientSolver::solve(const fisher::FisherOperator& fisher, const Eigen::VectorXd& g,
                                  double damping, solvers::SolveResult& result) {
  fisher::FisherSource source(fisher);
  method_->solve(source, g, damping, result);
}

void NaturalGradientSolver::solve(const fisher::FisherOperator& fisher, const Eigen::VectorXd& g,
                                  const Eigen::MatrixXd& output_weights, double damping,
                                  solvers::SolveResult& result) {
  fisher::cotangent_rows(output_weights, cotangent_);
  fisher::FisherSource source(fisher, g, cotangent_);
  method_->solve(source, g, damping, result);
}

}  // namespace fisherkit::agent
