#include "fisherkit/agent/td_targets.hpp"

#include <stdexcept>

namespace fisherkit::agent {

void td_targets(const fisher::Mlp& net, const Eigen::VectorXd& theta, const Batch& batch,
                double gamma, fisher::MlpWorkspace& ws, Eigen::VectorXd& targets) {
  if (targets.size() != batch.size())
    throw std::invalid_argument("td_targets: targets must have one entry per transition");
  net.forward(theta, batch.next_states, ws);
  const auto& qn = ws.output();
  for (int j = 0; j < batch.size(); ++j)
    targets[j] = batch.rewards[j] + (batch.terminal[j] ? 0.0 : gamma * qn.row(j).maxCoeff());
}

}  // namespace fisherkit::agent
