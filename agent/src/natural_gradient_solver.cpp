#include "fisherkit/agent/natural_gradient_solver.hpp"

#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include <chrono>
#include <optional>
#include <stdexcept>

namespace fisherkit::agent {

enum class Method { minres_qlp, cg, cholesky, gauss_jordan, cholmod, woodbury };

struct NaturalGradientSolver::Impl {
  Method method;
  solvers::MinresQlpOptions minres_options;
  solvers::MinresQlpWorkspace minres_ws;
  solvers::CgOptions cg_options;
  solvers::CgWorkspace cg_ws;
  Eigen::MatrixXd jacobian;
  // CHOLMOD's symbolic analysis of J's pattern. A network's Jacobian is dense, so the pattern of
  // one update is the pattern of the next: the analysis is done once per shape, not per update.
  std::optional<solvers::CholmodCholesky> cholmod;
  Eigen::Index cholmod_rows = -1;
};

namespace {
Method parse(const std::string& name) {
  if (name == "minres-qlp") return Method::minres_qlp;
  if (name == "cg") return Method::cg;
  if (name == "cholesky") return Method::cholesky;
  if (name == "gauss-jordan") return Method::gauss_jordan;
  if (name == "cholmod") return Method::cholmod;
  if (name == "woodbury") return Method::woodbury;
  throw std::invalid_argument(
      "unknown solver '" + name +
      "' (known: minres-qlp, cg, cholesky, gauss-jordan, cholmod, woodbury)");
}
}  // namespace

NaturalGradientSolver::NaturalGradientSolver(NaturalGradientSolverOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  impl_->method = parse(options_.method);
  if (!(options_.rtol > 0 && options_.rtol < 1))
    throw std::invalid_argument("natural-gradient solver: rtol must be in (0, 1)");
  if (options_.maxit < 1)
    throw std::invalid_argument("natural-gradient solver: maxit must be >= 1");
  // Pascanu's MinresQLP and Desjardins' LinCG both start from x = 0 and skip the exit check: the
  // step is used whatever the final status, and the two extra products would cost ~7% per update.
  impl_->minres_options.rtol = options_.rtol;
  impl_->minres_options.maxit = options_.maxit;
  impl_->minres_options.verify_at_exit = false;
  impl_->cg_options.rtol = options_.rtol;
  impl_->cg_options.maxit = options_.maxit;
  impl_->cg_options.verify_at_exit = false;
}

NaturalGradientSolver::~NaturalGradientSolver() = default;
NaturalGradientSolver::NaturalGradientSolver(NaturalGradientSolver&&) noexcept = default;
NaturalGradientSolver& NaturalGradientSolver::operator=(NaturalGradientSolver&&) noexcept = default;

bool NaturalGradientSolver::matrix_free() const {
  return impl_->method == Method::minres_qlp || impl_->method == Method::cg;
}

void NaturalGradientSolver::solve(Eigen::Index n, const Product& product, const Eigen::VectorXd& g,
                                  double damping, solvers::SolveResult& result) {
  Impl& s = *impl_;
  const auto op = solvers::make_operator(n, std::cref(product));
  if (s.method == Method::minres_qlp) {
    s.minres_options.damping = damping;
    solvers::minres_qlp(op, g, s.minres_options, s.minres_ws, result);
  } else if (s.method == Method::cg) {
    s.cg_options.damping = damping;
    solvers::cg(op, g, s.cg_options, s.cg_ws, result);
  } else {
    throw std::logic_error("the " + options_.method + " solver needs the Fisher operator itself");
  }
}

void NaturalGradientSolver::solve(const fisher::FisherOperator& fisher, const Eigen::VectorXd& g,
                                  double damping, solvers::SolveResult& result) {
  Impl& s = *impl_;
  switch (s.method) {
    case Method::minres_qlp:
    case Method::cg:
      solve(
          fisher.size(),
          [&fisher](solvers::ConstVectorRef v, solvers::VectorRef y) { fisher.apply(v, y); }, g,
          damping, result);
      return;
    case Method::cholesky: {
      const auto t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixXd f = fisher.explicit_matrix();
      result = solvers::dense_cholesky(f, g, damping);
      result.stats.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
    case Method::gauss_jordan: {
      const auto t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixXd f = fisher.explicit_matrix();
      result = solvers::gauss_jordan_solve(f, g, damping);
      result.stats.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
    case Method::cholmod: {
      const auto t0 = std::chrono::steady_clock::now();
      s.jacobian = fisher.jacobian();
      if (s.cholmod && s.cholmod_rows == s.jacobian.rows() &&
          s.cholmod->size() == s.jacobian.cols()) {
        s.cholmod->replace_factor(s.jacobian, fisher.scale());
      } else {
        s.cholmod.emplace(solvers::CholmodCholesky::from_factor(s.jacobian, fisher.scale()));
        s.cholmod_rows = s.jacobian.rows();
      }
      result = s.cholmod->solve(g, damping);
      result.stats.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
    case Method::woodbury: {
      const auto t0 = std::chrono::steady_clock::now();
      const auto factor = fisher.factor();
      solvers::WoodburyOptions o;
      o.scale = fisher.scale();
      result = solvers::woodbury_solve(factor, g, damping, o);
      result.stats.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
  }
}

}  // namespace fisherkit::agent
