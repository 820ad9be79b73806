#include "fisherkit/bench/reference_step.hpp"

#include "fisherkit/bench/step_metrics.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/fisher/jacobian.hpp>
#include <fisherkit/solvers/symmetric_eigen.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::bench {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("reference step: " + what);
}

ReferenceStep failed(Eigen::Index p, solvers::Status status, std::string message) {
  ReferenceStep ref;
  ref.status = status;
  ref.message = std::move(message);
  ref.x = Eigen::VectorXd::Constant(p, kNan);
  ref.eigenvalues = Eigen::VectorXd::Constant(p, kNan);
  ref.lambda_max = ref.lambda_min = kNan;
  return ref;
}

}  // namespace

void validate(const ReferenceOptions& o) {
  require(o.cross_check_max_params >= 0, "cross_check_max_params must be >= 0");
  require(o.refinement_steps >= 0, "refinement_steps must be >= 0");
}

ReferenceStep gram_reference(const Eigen::MatrixXd& jac, double scale, const Eigen::VectorXd& g,
                             double damping, int refinement_steps) {
  require(jac.rows() >= 1 && jac.cols() >= 1, "J must have at least one row and column");
  require(g.size() == jac.cols(), "g has " + std::to_string(g.size()) + " entries, J " +
                                      std::to_string(jac.cols()) + " columns");
  require(std::isfinite(scale) && scale > 0, "the scale s must be finite and > 0");
  require(std::isfinite(damping) && damping > 0, "the damping d must be finite and > 0");
  require(refinement_steps >= 0, "refinement_steps must be >= 0");
  const Eigen::Index m = jac.rows();
  const Eigen::Index p = jac.cols();
  if (!jac.allFinite()) return failed(p, solvers::Status::non_finite, "J has a non-finite entry");
  if (!g.allFinite()) return failed(p, solvers::Status::non_finite, "g has a non-finite entry");

  // The lower triangle is all the eigensolver reads; rankUpdate keeps G exactly symmetric.
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(m, m);
  gram.selfadjointView<Eigen::Lower>().rankUpdate(jac);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram, Eigen::ComputeEigenvectors);
  if (eig.info() != Eigen::Success) {
    return failed(p, solvers::Status::breakdown,
                  "the eigenvalue iteration of the Gram matrix J Jᵀ did not converge");
  }
  const Eigen::VectorXd& mu = eig.eigenvalues();
  const Eigen::MatrixXd& u = eig.eigenvectors();
  const Eigen::ArrayXd weight = scale / (scale * mu.array() + damping);

  // out = (r − s Jᵀ U diag(1/(s μ + d)) Uᵀ J r) / d = (F + d I)⁻¹ r.
  Eigen::VectorXd c(m);
  Eigen::VectorXd back(p);
  const auto apply_inverse = [&](const Eigen::VectorXd& r, Eigen::VectorXd& out) {
    c.noalias() = u.transpose() * (jac * r);
    c.array() *= weight;
    back.noalias() = jac.transpose() * (u * c);
    out = (r - back) / damping;
  };
  ReferenceStep ref;
  apply_inverse(g, ref.x);
  Eigen::VectorXd residual(p);
  Eigen::VectorXd correction(p);
  for (int step = 0; step < refinement_steps; ++step) {
    residual.noalias() = jac.transpose() * (jac * ref.x);
    residual = g - scale * residual - damping * ref.x;
    apply_inverse(residual, correction);
    ref.x += correction;
  }
  if (!ref.x.allFinite()) {
    return failed(p, solvers::Status::non_finite, "the Gram step is non-finite");
  }

  // F's spectrum: the s μ_i and, when p > m, p − m zeros; for p ≤ m the m − p smallest μ are the
  // rounding-level ones the rank of J rules out.
  ref.eigenvalues.setZero(p);
  const Eigen::Index kept = std::min(m, p);
  ref.eigenvalues.tail(kept) = scale * mu.tail(kept);
  // A rounding-level negative μ belongs below the zeros.
  std::sort(ref.eigenvalues.begin(), ref.eigenvalues.end());
  ref.lambda_min = ref.eigenvalues[0];
  ref.lambda_max = ref.eigenvalues[p - 1];
  ref.message = "the m x m Gram eigendecomposition (Woodbury identity)";
  return ref;
}

std::optional<CrossCheck> eigen_reference(const Eigen::MatrixXd& fisher, const Eigen::VectorXd& g,
                                          double damping, std::string& message) {
  const solvers::SymmetricEigen eig(fisher);
  if (!eig.ok()) {
    message = eig.message();
    return std::nullopt;
  }
  // d > 0 makes F + d I positive definite: the pseudoinverse solution is the solution.
  solvers::SolveResult r = eig.solve(g, damping);
  if (!solvers::found_solution(r.status)) {
    message = r.message;
    return std::nullopt;
  }
  return CrossCheck{std::move(r.x), eig.lambda_max()};
}

ReferenceStep reference_step(const FisherSystem& s, const ReferenceOptions& options) {
  validate(options);
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  const Eigen::MatrixXd jac = op.jacobian();
  ReferenceStep ref = gram_reference(jac, op.scale(), s.grad, s.damping, options.refinement_steps);
  if (!ref.ok() || op.size() > options.cross_check_max_params) return ref;
  // The same F as FisherOperator::explicit_matrix, from the J already at hand.
  ref.fisher = fisher::fisher_from_jacobian(jac, op.batch_size(), s.beta);
  std::string why;
  ref.cross_check = eigen_reference(ref.fisher, s.grad, s.damping, why);
  if (!ref.cross_check) ref.message += "; the p x p cross-check failed: " + why;
  return ref;
}

double study_residual(const FisherSystem& s, const ReferenceStep& ref, const Eigen::VectorXd& x) {
  if (ref.fisher.size() > 0) return relative_residual(ref.fisher, s.damping, x, s.grad);
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  Eigen::VectorXd fx(x.size());
  op.apply(x, fx);
  return relative_residual_of_product(fx, s.damping, x, s.grad);
}

double relative_difference(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  if (x.size() != y.size()) {
    throw std::invalid_argument("relative_difference: vectors of sizes " +
                                std::to_string(x.size()) + " and " + std::to_string(y.size()));
  }
  const double ny = y.norm();
  if (!x.allFinite() || !std::isfinite(ny) || ny == 0) return kNan;
  return (x - y).norm() / ny;
}

}  // namespace fisherkit::bench
