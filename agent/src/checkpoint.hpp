#pragma once
// The checkpoint file (agent/README.md, "The run folder"): native-endian binary, version 1.
//
//   magic "FKAGENT1" · u32 version · the configuration JSON · i64 episodes, steps, updates ·
//   α · d · wall time · the sums of update time, solve time and iterations · θ · the target's θ ·
//   u8 Adam flag and, when set, Adam's step count and moments · the ε schedule · the replay
//   memory · the exploration and replay engines (std::mt19937_64 text state) · u64 count and the
//   episode records (episode_record_fields, in order) · the end marker.

#include "fisherkit/agent/config.hpp"

#include "training_state.hpp"

#include <string>

namespace fisherkit::agent {

/// Writes the state atomically: a temporary file, fsync, then a rename over `path`.
void write_checkpoint(const std::string& path, const Config& config, const TrainingState& state);

/// Reads a checkpoint written with the same configuration (episodes aside) into `state`, which
/// keeps its shapes (network, memory, schedule kind) and is changed only once everything has been
/// read. std::runtime_error naming the file and the problem: missing, not a checkpoint, other
/// version, other configuration, wrong shapes, truncated or corrupt (a configuration that does
/// not parse or validate, a length or count beyond the bytes left, a negative counter, a replay
/// memory holding what a run with `num_actions` actions could not have stored). Nothing is
/// allocated on the word of a length prefix alone. The wall clock restarts from the saved time.
void read_checkpoint(const std::string& path, const Config& config, int num_actions,
                     TrainingState& state);

}  // namespace fisherkit::agent
