#pragma once
// What the study measures at one update: one row per (method, setting), one row of eigenvalue
// estimates per damping.

#include "fisherkit/bench/method.hpp"

#include <fisherkit/solvers/solve_result.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fisherkit::bench {

/// One method's step against the exact reference step (a row of per_update.csv).
struct MethodMetrics {
  Method method = nullptr;
  solvers::Status status = solvers::Status::solved_rtol;
  double step_norm = 0;          ///< ‖x‖
  double angle_to_exact = 0;     ///< radians between x and the reference step
  double relative_residual = 0;  ///< ‖(F + d I) x − g‖ / ‖g‖ with the explicit F
  int iterations = 0;            ///< Krylov iterations; 0 for direct methods
  std::int64_t operator_applications = 0;  ///< Fisher products F v (or J v + Jᵀ u pairs)
  double seconds = 0;  ///< wall time of the solve including what the method builds
  /// Radians between x and the p × p eigendecomposition's step; NaN without the cross-check.
  double angle_to_cross_check = 0;
  /// The setting (StudySetting::index) the row was solved under; its tolerance and cap are set
  /// for the Krylov methods only (the others do not read them), its damping for every method.
  int setting = 0;
  std::optional<solvers::KrylovSettings> krylov;
  double damping = 0;
};

/// The largest eigenvalue of the undamped F by each estimator and the reference step at one
/// damping (a row of eigen.csv). The estimates do not depend on d: made once per update, they
/// repeat in the rows of its other dampings.
struct EigenMetrics {
  double damping = 0;
  double lambda_max_exact = 0;    ///< s μmax from the eigendecomposition of the Gram J Jᵀ
  double lambda_max_power = 0;    ///< power iteration
  double lambda_max_lanczos = 0;  ///< Lanczos
  double lambda_max_paper = 0;    ///< gradient ascent on the Rayleigh quotient (Appendix C)
  std::int64_t power_operator_applications = 0;
  std::int64_t lanczos_operator_applications = 0;
  std::int64_t paper_operator_applications = 0;
  double exact_step_norm = 0;  ///< ‖x*‖ of the reference step
  /// The p × p eigendecomposition of F: its λmax, and ‖x* − x_eig‖ / ‖x_eig‖ between the two
  /// reference steps; NaN without the cross-check.
  double lambda_max_cross_check = 0;
  double cross_check_step_difference = 0;
};

struct UpdateReport {
  std::int64_t update = 0;
  int episode = 0;
  std::vector<MethodMetrics> methods;
  /// One per damping, in the order of the damping list.
  std::vector<EigenMetrics> eigen;
};

}  // namespace fisherkit::bench
