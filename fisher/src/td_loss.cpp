#include "fisherkit/fisher/td_loss.hpp"

#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

namespace {

void check_batch(const Mlp& net, const Matrix& states, const ConstIndexRef& actions,
                 ConstVectorRef targets) {
  const Eigen::Index n = states.rows();
  if (actions.size() != n)
    throw std::invalid_argument("td_loss: " + std::to_string(actions.size()) + " actions for " +
                                std::to_string(n) + " states");
  if (targets.size() != n)
    throw std::invalid_argument("td_loss: " + std::to_string(targets.size()) + " targets for " +
                                std::to_string(n) + " states");
  for (Eigen::Index j = 0; j < n; ++j)
    if (actions[j] < 0 || actions[j] >= net.outputs())
      throw std::invalid_argument("td_loss: action " + std::to_string(actions[j]) + " of sample " +
                                  std::to_string(j) + " is outside [0, " +
                                  std::to_string(net.outputs()) + ")");
  if (!targets.allFinite()) throw std::invalid_argument("td_loss: targets contain NaN or Inf");
}

}  // namespace

const Vector& td_residuals(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                           const ConstIndexRef& actions, ConstVectorRef targets,
                           TdLossWorkspace& ws) {
  check_batch(net, states, actions, targets);
  net.forward(theta, states, ws.net);
  const Matrix& q = ws.net.output();
  const Eigen::Index n = states.rows();
  ws.residuals.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) ws.residuals[j] = q(j, actions[j]) - targets[j];
  return ws.residuals;
}

namespace {

// Puts the residuals into the output-weight matrix (zero elsewhere) and returns the loss.
double residuals(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                 const ConstIndexRef& actions, ConstVectorRef targets, TdLossWorkspace& ws) {
  const Vector& r = td_residuals(net, theta, states, actions, targets, ws);
  const Eigen::Index n = states.rows();
  ws.output_weights.setZero(n, net.outputs());
  double sum = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    ws.output_weights(j, actions[j]) = r[j];
    sum += r[j] * r[j];
  }
  return sum / static_cast<double>(n);
}

}  // namespace

double td_loss(const Mlp& net, ConstVectorRef theta, const Matrix& states,
               const ConstIndexRef& actions, ConstVectorRef targets, TdLossWorkspace& ws) {
  return residuals(net, theta, states, actions, targets, ws);
}

double td_loss_and_gradient(const Mlp& net, ConstVectorRef theta, const Matrix& states,
                            const ConstIndexRef& actions, ConstVectorRef targets, VectorRef grad,
                            TdLossWorkspace& ws) {
  const double loss = residuals(net, theta, states, actions, targets, ws);
  ws.output_weights *= 2.0 / static_cast<double>(states.rows());
  net.vjp(theta, ws.output_weights, ws.net, grad);
  return loss;
}

}  // namespace fisherkit::fisher
