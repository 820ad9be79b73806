// A corrupt checkpoint is refused by Trainer::load_checkpoint with std::runtime_error naming the
// file and what is wrong, and the Trainer keeps its state: an embedded configuration that is not
// JSON or not valid, a length or count beyond the file's end (refused before it sizes an
// allocation: operator new is counted in this executable and refuses requests above 64 MiB), a
// negative counter, and a replay memory holding what the environment could not have produced.
// The corrupt checkpoints are real ones with one field overwritten.
#include "fisherkit/test_support/allocation_counter.hpp"

#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/test_support/checkpoint_layout.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

using namespace fisherkit::agent;
using fisherkit::test_support::AllocationWatch;
using fisherkit::test_support::checkpoint_layout;
using fisherkit::test_support::NewLimit;
using fisherkit::test_support::patched;
using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::with_config;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;

namespace {

Config small(const char* preset) {
  Config c = make_preset(preset, "CartPole-v0");
  c.seed = 7;
  c.episodes = 10;
  c.batch_size = 8;
  c.memory_size = 64;
  c.hidden_layers = {4};
  c.learning_starts = c.algorithm == Algorithm::dqn ? 16 : 0;
  if (c.target_update_every > 1) c.target_update_every = 20;
  return c;
}

// A checkpoint of `preset` after two episodes: enough for a full replay memory and updates.
std::string saved_checkpoint(const ScratchFolder& dir, const char* preset) {
  Trainer t(small(preset));
  t.run(2);
  const auto path = dir / "saved.bin";
  t.save_checkpoint(path.string());
  return read_file(path);
}

// Loads `bytes` from a file into a Trainer that has run one episode; expects a refusal whose
// message names the file and holds every one of `what`, and the Trainer left as it was.
void expect_refused(const ScratchFolder& dir, const char* preset, const std::string& bytes,
                    const std::vector<std::string>& what) {
  const auto path = (dir / "corrupt.bin").string();
  write_file(path, bytes);
  Trainer t(small(preset));
  t.run(1);
  const Eigen::VectorXd theta = t.parameters();
  const std::int64_t steps = t.total_steps();
  try {
    t.load_checkpoint(path);
    ADD_FAILURE() << "the corrupt checkpoint loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    for (const auto& w : what) EXPECT_THAT(e.what(), HasSubstr(w));
  }
  EXPECT_EQ(t.episodes_done(), 1);
  EXPECT_EQ(t.total_steps(), steps);
  EXPECT_EQ(t.parameters(), theta);
  EXPECT_EQ(t.run_episode().episode, 1) << "the Trainer cannot train on";
}

}  // namespace

TEST(CheckpointCorruption, AnUntouchedCheckpointLoads) {
  const ScratchFolder dir("agent");
  for (const char* preset : {"ngdqn-cg", "dqn-target"}) {
    const auto path = dir / "good.bin";
    write_file(path, saved_checkpoint(dir, preset));
    Trainer t(small(preset));
    t.load_checkpoint(path.string());
    EXPECT_EQ(t.episodes_done(), 2) << preset;
  }
}

TEST(CheckpointCorruption, AnEmbeddedConfigurationThatIsNotJsonIsNamedAsTheConfig) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "ngdqn-cg");
  expect_refused(dir, "ngdqn-cg", with_config(good, R"({"preset": )"),
                 {"checkpoint corrupt at config: not JSON"});
}

TEST(CheckpointCorruption, AnEmbeddedConfigurationWithMissingFieldsOrBadValuesIsNamedAsTheConfig) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "ngdqn-cg");
  expect_refused(dir, "ngdqn-cg", with_config(good, "{}"),
                 {"checkpoint corrupt at config", "missing field"});
  auto j = to_json(small("ngdqn-cg"));
  j["gamma"] = 2.0;
  expect_refused(dir, "ngdqn-cg", with_config(good, j.dump()),
                 {"checkpoint corrupt at config", "gamma"});
  j = to_json(small("ngdqn-cg"));
  j["episodes"] = 1e99;  // a float in an integer field
  expect_refused(dir, "ngdqn-cg", with_config(good, j.dump()),
                 {"checkpoint corrupt at config", "episodes"});
}

// The fuzzers' 22-byte file: the magic, version 1, a 4 GiB length and "{}".
TEST(CheckpointCorruption, A4GiBLengthPrefixInA22ByteFileIsRefusedWithoutALargeAllocation) {
  const ScratchFolder dir("agent");
  std::string bytes = std::string("FKAGENT1") + std::string("\x01\0\0\0", 4);
  bytes += std::string("\xff\xff\xff\xff\0\0\0\0", 8) + "{}";
  ASSERT_EQ(bytes.size(), 22u);
  const NewLimit limit(std::size_t{64} << 20);
  const AllocationWatch watch;
  expect_refused(dir, "ngdqn-cg", bytes,
                 {"checkpoint corrupt at config: 4294967295 bytes announced, 2 left"});
  EXPECT_LT(watch.largest_new(), std::size_t{1} << 20);
}

TEST(CheckpointCorruption, ALengthPrefixBeyondTheFileLaterOnIsRefusedWithoutALargeAllocation) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "dqn-target");
  const auto at = checkpoint_layout(good).replay_actions;
  const std::size_t left = good.size() - at - 8;
  const NewLimit limit(std::size_t{64} << 20);
  const AllocationWatch watch;
  expect_refused(dir, "dqn-target", patched<std::uint64_t>(good, at, std::uint64_t{1} << 32),
                 {"checkpoint corrupt at replay actions: 17179869184 bytes announced, " +
                  std::to_string(left) + " left"});
  EXPECT_LT(watch.largest_new(), std::size_t{1} << 20);
}

// The fuzzers' E: episode count and record count both 2^40 (80 TB of records).
TEST(CheckpointCorruption, AnEpisodeRecordCountBeyondTheFileIsRefused) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "ngdqn-cg");
  const auto l = checkpoint_layout(good);
  const std::int64_t n = std::int64_t{1} << 40;
  const std::string bytes =
      patched(patched(good, l.episodes, n), l.records, static_cast<std::uint64_t>(n));
  const NewLimit limit(std::size_t{64} << 20);
  expect_refused(dir, "ngdqn-cg", bytes, {"checkpoint corrupt at episode records", "announced"});
}

TEST(CheckpointCorruption, NegativeCountersAreRefused) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "ngdqn-cg");
  const auto l = checkpoint_layout(good);
  expect_refused(dir, "ngdqn-cg", patched<std::int64_t>(good, l.episodes, -1),
                 {"checkpoint corrupt at episode count: -1 is not a count"});
  expect_refused(dir, "ngdqn-cg", patched<std::int64_t>(good, l.episodes + 8, -5),
                 {"checkpoint corrupt at step count: -5 is not a count"});
  // One the run would overflow counting on.
  expect_refused(dir, "ngdqn-cg",
                 patched(good, l.episodes + 16, std::numeric_limits<std::int64_t>::max()),
                 {"checkpoint corrupt at update count"});
}

// The fuzzers' F: action 7 for CartPole's 2 actions. DQN's update would read Q past its end,
// NGDQN's TD loss would throw only after a resumed run had rewritten its files: both are refused
// at load.
TEST(CheckpointCorruption, ReplayActionsOutsideTheEnvironmentsAreRefusedAtLoad) {
  const ScratchFolder dir("agent");
  for (const char* preset : {"ngdqn-cg", "dqn-target"}) {
    SCOPED_TRACE(preset);
    const std::string good = saved_checkpoint(dir, preset);
    const auto first_action = checkpoint_layout(good).replay_actions + 8;
    expect_refused(dir, preset, patched<std::int32_t>(good, first_action + 4 * 3, 7),
                   {"replay memory is corrupt: transition 3 has action 7, outside [0, 2)"});
    expect_refused(dir, preset, patched<std::int32_t>(good, first_action, -1),
                   {"transition 0 has action -1"});
  }
}

TEST(CheckpointCorruption, AReplayFillLevelNoRingBufferHasIsRefused) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "ngdqn-cg");
  const auto at = checkpoint_layout(good).replay_size;
  expect_refused(dir, "ngdqn-cg", patched<std::int32_t>(good, at, 65),
                 {"replay memory is corrupt: fill level 65"});
}

// The solvers refuse a negative damping, and a run started at d > 0 never reaches 0.
TEST(CheckpointCorruption, ADampingTheRunCouldNotHaveReachedIsRefused) {
  const ScratchFolder dir("agent");
  const std::string good = saved_checkpoint(dir, "ngdqn-cg");
  const auto at = checkpoint_layout(good).damping;
  for (const double d : {-1.0, 0.0, std::numeric_limits<double>::quiet_NaN()})
    expect_refused(dir, "ngdqn-cg", patched(good, at, d), {"checkpoint corrupt at damping"});
}
