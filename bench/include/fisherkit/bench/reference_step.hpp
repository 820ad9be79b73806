#pragma once
// The exact reference step x* = V diag(1/(λ + d)) Vᵀ g from the eigendecomposition of
// the explicit F, with F itself (for residuals) and its extreme eigenvalues.

#include "fisherkit/bench/fisher_system.hpp"

#include <Eigen/Core>

namespace fisherkit::bench {

struct ReferenceStep {
  Eigen::MatrixXd fisher;       ///< explicit F (p × p)
  Eigen::VectorXd x;            ///< (F + d I)⁻¹ g
  Eigen::VectorXd eigenvalues;  ///< of F, ascending
  double lambda_max = 0;
  double lambda_min = 0;
};

ReferenceStep reference_step(const FisherSystem& system);

}  // namespace fisherkit::bench
