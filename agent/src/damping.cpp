#include "fisherkit/agent/damping.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fisherkit::agent {

double lm_rho(double loss_old, double loss_new, double learning_rate, double g_dot_x) {
  const double predicted = -learning_rate * g_dot_x;
  if (predicted == 0 || !std::isfinite(predicted)) return std::numeric_limits<double>::quiet_NaN();
  return (loss_new - loss_old) / predicted;
}

double lm_update_damping(double damping, double rho, const LmDampingOptions& o) {
  if (rho < o.lower) return damping > 0 ? std::min(damping * o.increase, o.max) : o.reset;
  if (rho > o.upper && damping > o.min_for_decrease) return damping * o.decrease;
  return damping;
}

}  // namespace fisherkit::agent
