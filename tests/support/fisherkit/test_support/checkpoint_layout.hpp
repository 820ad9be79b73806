#pragma once
// Where the fields of an agent checkpoint (agent/README.md, "The run folder") sit, found by reading
// a real one field by field, so that a test can corrupt exactly one of them.
#include "fisherkit/agent/binary_io.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

namespace fisherkit::test_support {

/// Byte offsets into a checkpoint.
struct CheckpointLayout {
  std::size_t config_length = 12;  ///< u64 length of the configuration JSON, which follows it
  std::size_t episodes = 0;        ///< i64 episode count; the step and update counts follow
  std::size_t damping = 0;         ///< double d
  std::size_t replay_size = 0;     ///< i32 fill level of the replay memory; its position follows
  std::size_t replay_actions = 0;  ///< u64 count of the replay actions, then the i32 actions
  std::size_t records = 0;         ///< u64 count of the episode records, then the records
};

inline CheckpointLayout checkpoint_layout(const std::string& checkpoint) {
  namespace bin = agent::binary;
  std::istringstream in(checkpoint);
  const auto here = [&] { return static_cast<std::size_t>(in.tellg()); };
  CheckpointLayout l;
  in.seekg(static_cast<std::streamoff>(l.config_length));
  bin::read_string(in, "config");
  l.episodes = here();
  for (const char* what : {"episodes", "steps", "updates"}) bin::read<std::int64_t>(in, what);
  bin::read<double>(in, "learning rate");
  l.damping = here();
  for (const char* what : {"damping", "wall", "update time", "solve time", "iterations"})
    bin::read<double>(in, what);
  bin::read_vector<double>(in, "theta");
  bin::read_vector<double>(in, "target");
  if (bin::read<std::uint8_t>(in, "adam flag") != 0) {
    bin::read<std::int64_t>(in, "adam steps");
    bin::read_vector<double>(in, "m");
    bin::read_vector<double>(in, "v");
  }
  bin::read<std::int32_t>(in, "epsilon kind");
  for (const char* what : {"start", "decay", "final"}) bin::read<double>(in, what);
  for (const char* what : {"steps", "t"}) bin::read<std::int64_t>(in, what);
  bin::read<double>(in, "epsilon");
  bin::read<std::int32_t>(in, "capacity");
  bin::read<std::int32_t>(in, "observations");
  l.replay_size = here();
  bin::read<std::int32_t>(in, "size");
  bin::read<std::int32_t>(in, "position");
  bin::read_vector<double>(in, "states");
  bin::read_vector<double>(in, "next states");
  l.replay_actions = here();
  bin::read_vector<int>(in, "actions");
  bin::read_vector<double>(in, "rewards");
  bin::read_vector<std::uint8_t>(in, "terminal");
  bin::read_string(in, "explore engine");
  bin::read_string(in, "replay engine");
  l.records = here();
  return l;
}

/// `bytes` with the value at `offset` overwritten by v.
template <class T>
std::string patched(std::string bytes, std::size_t offset, T v) {
  std::memcpy(bytes.data() + offset, &v, sizeof v);
  return bytes;
}

/// A checkpoint whose embedded configuration is `config` (its length prefix set to match); the
/// rest of `bytes` is kept.
inline std::string with_config(const std::string& bytes, const std::string& config) {
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + 12, sizeof n);
  const auto length = static_cast<std::uint64_t>(config.size());
  return bytes.substr(0, 12) + std::string(reinterpret_cast<const char*>(&length), 8) + config +
         bytes.substr(20 + n);
}

}  // namespace fisherkit::test_support
