#include "fisherkit/bench/step_metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::bench {

double angle_between(const Eigen::Ref<const Eigen::VectorXd>& a,
                     const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument("angle_between: vectors of sizes " + std::to_string(a.size()) +
                                " and " + std::to_string(b.size()));
  }
  const double na = a.norm();
  const double nb = b.norm();
  if (!std::isfinite(na) || !std::isfinite(nb)) return std::numeric_limits<double>::quiet_NaN();
  if (na == 0 && nb == 0) return 0;
  if (na == 0 || nb == 0) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd ua = a / na;
  const Eigen::VectorXd ub = b / nb;
  return 2 * std::atan2((ua - ub).norm(), (ua + ub).norm());
}

double relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& fisher, double damping,
                         const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& g) {
  if (fisher.rows() != fisher.cols() || fisher.rows() != x.size() || x.size() != g.size()) {
    throw std::invalid_argument("relative_residual: F is " + std::to_string(fisher.rows()) + " x " +
                                std::to_string(fisher.cols()) + ", x has " +
                                std::to_string(x.size()) + " and g " + std::to_string(g.size()) +
                                " entries");
  }
  Eigen::VectorXd r = g;
  r.noalias() -= fisher * x;
  r -= damping * x;
  const double gn = g.norm();
  return gn > 0 ? r.norm() / gn : r.norm();
}

double relative_residual_of_product(const Eigen::Ref<const Eigen::VectorXd>& fx, double damping,
                                    const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& g) {
  if (fx.size() != x.size() || x.size() != g.size()) {
    throw std::invalid_argument("relative_residual: F x has " + std::to_string(fx.size()) +
                                " entries, x " + std::to_string(x.size()) + " and g " +
                                std::to_string(g.size()));
  }
  const Eigen::VectorXd r = g - fx - damping * x;
  const double gn = g.norm();
  return gn > 0 ? r.norm() / gn : r.norm();
}

}  // namespace fisherkit::bench
