#include "fisherkit/bench/reference_step.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/symmetric_eigen.hpp>

#include <stdexcept>

namespace fisherkit::bench {

ReferenceStep reference_step(const FisherSystem& s) {
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  ReferenceStep ref;
  ref.fisher = op.explicit_matrix();
  const solvers::SymmetricEigen eig(ref.fisher);
  if (!eig.ok()) throw std::runtime_error("reference step: " + eig.message());
  // d > 0 makes F + d I positive definite: the pseudoinverse solution is the solution.
  ref.x = eig.solve(s.grad, s.damping).x;
  ref.eigenvalues = eig.eigenvalues();
  ref.lambda_min = eig.lambda_min();
  ref.lambda_max = eig.lambda_max();
  return ref;
}

}  // namespace fisherkit::bench
