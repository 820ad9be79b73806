#pragma once
// The two small training configurations the checkpoint fuzz target restores into, shared with
// the seed writer that saves its seed checkpoints (a checkpoint loads only into a Trainer of the
// configuration that wrote it).
#include "fisherkit/agent/config.hpp"

namespace fisherkit::fuzz {

inline agent::Config checkpoint_config(bool dqn) {
  agent::Config c = agent::make_preset(dqn ? "dqn-target" : "ngdqn-cg", "CartPole-v0");
  c.seed = 5;
  c.episodes = 1000;
  c.hidden_layers = {4};
  c.batch_size = 8;
  c.memory_size = 64;
  c.learning_starts = dqn ? 16 : 0;
  if (dqn) c.target_update_every = 20;
  return c;
}

}  // namespace fisherkit::fuzz
