#pragma once
// How a step compares with the exact one: the angle between them and the residual it leaves.

#include <Eigen/Core>

namespace fisherkit::bench {

/// The angle in radians, in [0, π], between a and b, the paper's arccos(â · b̂) computed as
/// 2 atan2(‖â − b̂‖, ‖â + b̂‖): arccos loses half the digits near 0 (an angle of 1e-8 rad would
/// read as 0 or 1.5e-8), the atan2 form keeps full relative accuracy at every angle.
/// Both zero gives 0; exactly one zero (or a non-finite entry) gives NaN.
double angle_between(const Eigen::Ref<const Eigen::VectorXd>& a,
                     const Eigen::Ref<const Eigen::VectorXd>& b);

/// ‖(F + d I) x − g‖ / ‖g‖ with an explicit F (a zero g gives ‖(F + d I) x‖).
double relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& fisher, double damping,
                         const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& g);

/// The same from the product F x, for an F that is never formed.
double relative_residual_of_product(const Eigen::Ref<const Eigen::VectorXd>& fx, double damping,
                                    const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& g);

}  // namespace fisherkit::bench
