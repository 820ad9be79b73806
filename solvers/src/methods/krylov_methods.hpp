#pragma once
// Internal: what the two Krylov methods' registry entries share — the settings they read, the
// workspace they keep across solves and the source seen as an operator.

#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/solve_method.hpp"
#include "fisherkit/solvers/system_source.hpp"

namespace fisherkit::solvers::detail {

/// Options, Workspace: the solver's (MinresQlpOptions, MinresQlpWorkspace, …); Solve: a
/// callable (op, b, options, workspace, result) running it.
template <class Options, class Workspace, class Solve>
class KrylovMethod final : public SolveMethod {
 public:
  KrylovMethod(const MethodInfo& info, const MethodSettings& s, Options options, Solve solve)
      : SolveMethod(info), options_(std::move(options)), solve_(std::move(solve)) {
    options_.rtol = s.rtol;
    options_.maxit = s.maxit;
    options_.verify_at_exit = s.verify_at_exit;
    options_.x0 = s.x0;
  }
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    options_.damping = damping;
    const auto op = make_operator(system.size(),
                                  [&system](ConstVectorRef x, VectorRef y) { system.apply(x, y); });
    solve_(op, b, options_, workspace_, result);
  }

 private:
  Options options_;
  Workspace workspace_;
  Solve solve_;
};

template <class Workspace, class Options, class Solve>
std::unique_ptr<SolveMethod> make_krylov(const MethodInfo& info, const MethodSettings& s,
                                         Options options, Solve solve) {
  return std::make_unique<KrylovMethod<Options, Workspace, Solve>>(info, s, std::move(options),
                                                                   std::move(solve));
}

}  // namespace fisherkit::solvers::detail
