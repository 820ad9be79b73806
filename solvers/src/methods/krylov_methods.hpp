#pragma once
// Internal: what the Krylov methods' registry entries share — the settings they read, the
// workspace they keep across solves, the source seen as an operator and, for the preconditioned
// entries, the Jacobi preconditioner built from the source's diagonal.

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_method.hpp"
#include "fisherkit/solvers/system_source.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers::detail {

/// How a Krylov entry preconditions its solves.
enum class Preconditioning {
  none,
  /// M = diag(A) + d I, from the source's diagonal (Input::diagonal), built on every solve.
  jacobi,
};

/// Options, Workspace: the solver's (MinresQlpOptions, MinresQlpWorkspace, …); Solve: a
/// callable (op, b, options, workspace, result) running it.
template <class Options, class Workspace, class Solve>
class KrylovMethod final : public SolveMethod {
 public:
  KrylovMethod(const MethodInfo& info, const MethodSettings& s, Options options, Solve solve,
               Preconditioning preconditioning)
      : SolveMethod(info),
        options_(std::move(options)),
        solve_(std::move(solve)),
        jacobi_(preconditioning == Preconditioning::jacobi) {
    options_.rtol = s.rtol;
    options_.maxit = s.maxit;
    options_.verify_at_exit = s.verify_at_exit;
    options_.x0 = s.x0;
    // The object is neither copied nor moved (SolveMethod), so `this` stays valid.
    if (jacobi_)
      options_.preconditioner = [this](ConstVectorRef r, VectorRef z) {
        z = r.cwiseProduct(inverse_diagonal_);
      };
  }
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    options_.damping = damping;
    const auto op = make_operator(system.size(),
                                  [&system](ConstVectorRef x, VectorRef y) { system.apply(x, y); });
    if (!jacobi_) {
      solve_(op, b, options_, workspace_, result);
      return;
    }
    const Stopwatch clock;
    choose_input(system);
    build_jacobi(system, damping);
    const double build_seconds = clock.seconds();
    solve_(op, b, options_, workspace_, result);
    // The solver times its own iterations; the preconditioner is part of the method's cost.
    result.stats.seconds += build_seconds;
  }

 private:
  // M⁻¹ = 1 / (a_ii + d). The Krylov methods need M SPD, which a PSD A (every Fisher) gives for
  // d > 0; for an indefinite A (MINRES-QLP's domain) or a zero diagonal entry at d = 0 the
  // magnitude, or 1 where it vanishes, keeps M SPD without changing the system solved. A NaN or
  // Inf diagonal passes through, so the solver reports Status::non_finite.
  void build_jacobi(SystemSource& system, double damping) {
    system.diagonal(inverse_diagonal_);
    if (inverse_diagonal_.size() != system.size())
      throw std::logic_error("the source's diagonal has size " +
                             std::to_string(inverse_diagonal_.size()) + ", expected " +
                             std::to_string(system.size()));
    for (double& m : inverse_diagonal_) {
      const double shifted = std::abs(m + damping);
      m = shifted == 0 ? 1.0 : 1.0 / shifted;
    }
  }

  Options options_;
  Workspace workspace_;
  Solve solve_;
  bool jacobi_;
  Vector inverse_diagonal_;
};

template <class Workspace, class Options, class Solve>
std::unique_ptr<SolveMethod> make_krylov(const MethodInfo& info, const MethodSettings& s,
                                         Options options, Solve solve,
                                         Preconditioning p = Preconditioning::none) {
  return std::make_unique<KrylovMethod<Options, Workspace, Solve>>(info, s, std::move(options),
                                                                   std::move(solve), p);
}

/// The CG method of `info`'s entry, plain or Jacobi-preconditioned (defined in cg_method.cpp,
/// shared by the cg and cg-jacobi entries).
std::unique_ptr<SolveMethod> make_cg(const MethodInfo& info, const MethodSettings& s,
                                     Preconditioning p);

/// The MINRES-QLP method of `info`'s entry with the settings' MINRES-QLP options (defined in
/// minres_qlp_method.cpp, shared by the minres-qlp and minres-qlp-jacobi entries).
std::unique_ptr<SolveMethod> make_minres_qlp(const MethodInfo& info, const MethodSettings& s,
                                             Preconditioning p);

}  // namespace fisherkit::solvers::detail
