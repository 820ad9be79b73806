#pragma once
// One update's damped Fisher system (F + d I) x = g, as the study receives it from live training
// or from a Fisher log: F = (β²/n) JᵀJ is defined by the network, θ and the batch of states.

#include <fisherkit/fisher/mlp.hpp>

#include <cstdint>

namespace fisherkit::bench {

/// Everything by reference: the study reads it and copies nothing it does not need.
struct FisherSystem {
  const fisher::Mlp& net;
  const Eigen::VectorXd& theta;   ///< parameters (layout of mlp.hpp)
  const Eigen::MatrixXd& states;  ///< n × inputs
  const Eigen::VectorXd& grad;    ///< g, the TD-loss gradient
  double damping = 0;             ///< d > 0
  double beta = 1;                ///< β of F = (β²/n) JᵀJ
  std::int64_t update = 0;
  std::int64_t episode = 0;
};

}  // namespace fisherkit::bench
