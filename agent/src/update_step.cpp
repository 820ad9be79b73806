#include "update_step.hpp"

#include "fisherkit/agent/td_targets.hpp"

#include "dqn_step.hpp"
#include "natural_gradient_step.hpp"

namespace fisherkit::agent {

void TdMinibatch::draw(TrainingState& s, const fisher::Mlp& net, const Eigen::VectorXd& bootstrap) {
  s.memory.sample(n_, with_replacement_, s.replay_rng, batch_);
  td_targets(net, bootstrap, batch_, gamma_, next_ws_, targets_);
  if (!targets_.allFinite()) fault(s, "non-finite TD target");
}

std::unique_ptr<UpdateStep> make_update_step(const Config& config, const fisher::Mlp& net) {
  if (config.algorithm == Algorithm::ngdqn)
    return std::make_unique<NaturalGradientStep>(config, net);
  return std::make_unique<DqnStep>(config, net);
}

}  // namespace fisherkit::agent
