// SuiteSparse CHOLMOD. From a factor J it factorises s JᵀJ + d I directly (cholmod_factorize_p
// with beta) and keeps the symbolic analysis for every later J of the same shape: a network's
// Jacobian is dense, so one update's pattern is the next one's. From an explicit A it
// factorises A + d I.
#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_method.hpp"

#include <optional>

namespace fisherkit::solvers {
namespace {

class CholmodMethod final : public SolveMethod {
 public:
  using SolveMethod::SolveMethod;
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    const detail::Stopwatch clock;
    if (choose_input(system) == Input::factor) {
      const Matrix& j = system.factor();
      const double scale = system.factor_scale();
      if (chol_ && analysed_rows_ == j.rows() && chol_->size() == j.cols()) {
        chol_->replace_factor(j, scale);
      } else {
        chol_.emplace(CholmodCholesky::from_factor(j, scale));
        analysed_rows_ = j.rows();
      }
    } else {
      chol_.emplace(CholmodCholesky::from_symmetric(system.matrix()));
      analysed_rows_ = -1;  // not a factor's analysis: never reused by replace_factor
    }
    result = chol_->solve(b, damping);
    result.stats.seconds = clock.seconds();
  }

 private:
  std::optional<CholmodCholesky> chol_;
  Eigen::Index analysed_rows_ = -1;
};

}  // namespace

extern constinit const MethodInfo cholmod_method{
    "cholmod",
    "sparse Cholesky (SuiteSparse CHOLMOD), from J: one symbolic analysis for every update",
    {Input::factor, Input::matrix},
    /*exact=*/true,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings&) -> std::unique_ptr<SolveMethod> {
      return std::make_unique<CholmodMethod>(cholmod_method);
    }};

}  // namespace fisherkit::solvers
