#include "fisherkit/agent/replay_memory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <string>

using fisherkit::agent::Batch;
using fisherkit::agent::ReplayMemory;

namespace {
Eigen::VectorXd obs(double v) {
  return Eigen::VectorXd::Constant(2, v);
}

void fill(ReplayMemory& m, int count) {
  for (int i = 0; i < count; ++i) m.push(obs(i), i % 3, 10.0 * i, obs(i + 0.5), i % 4 == 0);
}
}  // namespace

TEST(ReplayMemory, StoresTransitionsInOrderUntilFull) {
  ReplayMemory m(5, 2);
  fill(m, 3);
  EXPECT_EQ(m.size(), 3);
  EXPECT_EQ(m.next_index(), 3);
  EXPECT_DOUBLE_EQ(m.state(1)[0], 1.0);
  EXPECT_DOUBLE_EQ(m.next_state(1)[1], 1.5);
  EXPECT_EQ(m.action(2), 2);
  EXPECT_DOUBLE_EQ(m.reward(2), 20.0);
  EXPECT_TRUE(m.terminal(0));
  EXPECT_FALSE(m.terminal(1));
}

TEST(ReplayMemory, OverwritesTheOldestWhenFull) {
  ReplayMemory m(4, 2);
  fill(m, 6);  // transitions 4 and 5 overwrite slots 0 and 1
  EXPECT_EQ(m.size(), 4);
  EXPECT_EQ(m.next_index(), 2);
  EXPECT_DOUBLE_EQ(m.state(0)[0], 4.0);
  EXPECT_DOUBLE_EQ(m.state(1)[0], 5.0);
  EXPECT_DOUBLE_EQ(m.state(2)[0], 2.0);
}

TEST(ReplayMemory, SamplingWithoutReplacementGivesDistinctIndices) {
  ReplayMemory m(100, 2);
  fill(m, 50);
  std::mt19937_64 rng(7);
  std::vector<int> idx;
  for (int trial = 0; trial < 50; ++trial) {
    m.sample_indices(50, false, rng, idx);
    std::set<int> distinct(idx.begin(), idx.end());
    EXPECT_EQ(distinct.size(), 50u);
    EXPECT_EQ(*distinct.begin(), 0);
    EXPECT_EQ(*distinct.rbegin(), 49);
  }
}

TEST(ReplayMemory, SamplingWithReplacementRepeatsIndices) {
  ReplayMemory m(100, 2);
  fill(m, 10);
  std::mt19937_64 rng(7);
  std::vector<int> idx;
  m.sample_indices(64, true, rng, idx);
  std::set<int> distinct(idx.begin(), idx.end());
  EXPECT_LT(distinct.size(), idx.size());
  for (int i : idx) {
    EXPECT_GE(i, 0);
    EXPECT_LT(i, 10);
  }
}

// Uniformity: every stored transition is drawn about equally often (chi-square-like bound).
TEST(ReplayMemory, SamplingIsUniformOverTheStoredTransitions) {
  for (bool replacement : {true, false}) {
    ReplayMemory m(20, 2);
    fill(m, 10);
    std::mt19937_64 rng(11);
    std::vector<int> counts(10, 0), idx;
    const int rounds = 4000;
    for (int r = 0; r < rounds; ++r) {
      m.sample_indices(5, replacement, rng, idx);
      for (int i : idx) ++counts[i];
    }
    const double expected = rounds * 5 / 10.0;
    for (int c : counts) EXPECT_NEAR(c, expected, 0.1 * expected) << "replacement " << replacement;
  }
}

TEST(ReplayMemory, GatherCopiesTheChosenTransitions) {
  ReplayMemory m(10, 2);
  fill(m, 6);
  Batch b;
  m.gather({5, 0, 5}, b);
  ASSERT_EQ(b.size(), 3);
  EXPECT_DOUBLE_EQ(b.states(0, 0), 5.0);
  EXPECT_DOUBLE_EQ(b.next_states(1, 1), 0.5);
  EXPECT_EQ(b.actions[0], 2);
  EXPECT_DOUBLE_EQ(b.rewards[2], 50.0);
  EXPECT_EQ(b.terminal[1], 1);
  EXPECT_EQ(b.terminal[0], 0);
}

TEST(ReplayMemory, SameSeedSameSample) {
  ReplayMemory m(100, 2);
  fill(m, 80);
  std::mt19937_64 a(3), b(3);
  std::vector<int> ia, ib;
  m.sample_indices(32, true, a, ia);
  m.sample_indices(32, true, b, ib);
  EXPECT_EQ(ia, ib);
}

TEST(ReplayMemory, SaveLoadRoundTripsExactly) {
  ReplayMemory m(8, 2);
  fill(m, 11);
  std::stringstream ss;
  m.save(ss);
  ReplayMemory r(8, 2);
  r.load(ss, 3);
  EXPECT_EQ(r.size(), m.size());
  EXPECT_EQ(r.next_index(), m.next_index());
  for (int i = 0; i < m.size(); ++i) {
    EXPECT_EQ(r.state(i), m.state(i));
    EXPECT_EQ(r.next_state(i), m.next_state(i));
    EXPECT_EQ(r.action(i), m.action(i));
    EXPECT_EQ(r.reward(i), m.reward(i));
    EXPECT_EQ(r.terminal(i), m.terminal(i));
  }
}

TEST(ReplayMemory, LoadRejectsAnotherShapeAndTruncation) {
  ReplayMemory m(8, 2);
  fill(m, 3);
  std::stringstream ss;
  m.save(ss);
  ReplayMemory other(9, 2);
  EXPECT_THROW(other.load(ss, 3), std::runtime_error);
  std::string bytes;
  {
    std::stringstream s2;
    m.save(s2);
    bytes = s2.str();
  }
  std::stringstream cut(bytes.substr(0, bytes.size() - 5));
  ReplayMemory same(8, 2);
  EXPECT_THROW(same.load(cut, 3), std::runtime_error);
}

namespace {

// save() of a memory of 8 slots, 2 observations and 5 transitions (actions 0, 1, 2, 0, 1), and
// where in those bytes transition i's fields are: after capacity, observation size, fill level
// and write position (i32 each) come the states, next states, actions, rewards and terminal flags,
// each a u64 length and the values.
struct SavedMemory {
  static constexpr int kSize = 5;
  std::string bytes;
  SavedMemory() {
    ReplayMemory m(8, 2);
    fill(m, kSize);
    std::stringstream ss;
    m.save(ss);
    bytes = ss.str();
  }
  static std::size_t states(int i) { return 16 + 8 + 16 * i; }
  static std::size_t next_states(int i) { return states(kSize) + 8 + 16 * i; }
  static std::size_t action(int i) { return next_states(kSize) + 8 + 4 * i; }
  static std::size_t reward(int i) { return action(kSize) + 8 + 8 * i; }
  static std::size_t terminal(int i) { return reward(kSize) + 8 + i; }
  template <class T>
  void put(std::size_t at, T v) {
    std::memcpy(bytes.data() + at, &v, sizeof v);
  }
};

// Loads `bytes` into a memory already holding other transitions; expects the refusal to say
// `what` and the memory to be left as it was.
void expect_refused(const std::string& bytes, const std::string& what) {
  ReplayMemory r(8, 2);
  r.push(obs(9), 1, 99.0, obs(9.5), false);
  std::stringstream in(bytes);
  try {
    r.load(in, 3);
    ADD_FAILURE() << "loaded, expected a refusal naming " << what;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(what));
  }
  EXPECT_EQ(r.size(), 1);
  EXPECT_EQ(r.action(0), 1);
  EXPECT_EQ(r.reward(0), 99.0);
}

}  // namespace

TEST(ReplayMemory, LoadRefusesActionsTheEnvironmentDoesNotHave) {
  for (const int action : {3, 7, -1}) {
    SavedMemory saved;
    saved.put<std::int32_t>(SavedMemory::action(2), action);
    expect_refused(saved.bytes,
                   "transition 2 has action " + std::to_string(action) + ", outside [0, 3)");
  }
  // The same bytes load where the environment has that many actions.
  SavedMemory saved;
  saved.put<std::int32_t>(SavedMemory::action(2), 7);
  ReplayMemory r(8, 2);
  std::stringstream in(saved.bytes);
  r.load(in, 8);
  EXPECT_EQ(r.action(2), 7);
}

TEST(ReplayMemory, LoadRefusesTerminalFlagsOtherThanZeroOrOne) {
  SavedMemory saved;
  saved.put<std::uint8_t>(SavedMemory::terminal(4), 2);
  expect_refused(saved.bytes, "transition 4 has terminal flag 2");
}

TEST(ReplayMemory, LoadRefusesNonFiniteStatesAndRewards) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  SavedMemory reward, state, next_state;
  reward.put(SavedMemory::reward(1), nan);
  expect_refused(reward.bytes, "transition 1 has a non-finite reward");
  state.put(SavedMemory::states(3) + 8, inf);
  expect_refused(state.bytes, "transition 3 has a non-finite state");
  next_state.put(SavedMemory::next_states(0), -inf);
  expect_refused(next_state.bytes, "transition 0 has a non-finite state or next state");
}

TEST(ReplayMemory, LoadRefusesAFillLevelAndPositionNoRingBufferHas) {
  // Not yet full (5 of 8): the next push writes slot 5, so a position of 2 cannot be.
  SavedMemory saved;
  saved.put<std::int32_t>(12, 2);
  expect_refused(saved.bytes, "fill level 5 and write position 2 with capacity 8");
  SavedMemory negative;
  negative.put<std::int32_t>(8, -1);
  expect_refused(negative.bytes, "fill level -1");
}

TEST(ReplayMemory, LoadRefusesALengthBeyondTheStreamBeforeAllocating) {
  SavedMemory saved;
  saved.put<std::uint64_t>(SavedMemory::action(0) - 8, std::uint64_t{1} << 40);
  expect_refused(saved.bytes,
                 "checkpoint corrupt at replay actions: 4398046511104 bytes announced");
}

TEST(ReplayMemory, MisuseIsAnError) {
  EXPECT_THROW(ReplayMemory(0, 2), std::invalid_argument);
  ReplayMemory m(4, 2);
  std::mt19937_64 rng(1);
  std::vector<int> idx;
  EXPECT_THROW(m.sample_indices(1, true, rng, idx), std::invalid_argument);  // empty
  fill(m, 2);
  EXPECT_THROW(m.sample_indices(3, false, rng, idx), std::invalid_argument);
  EXPECT_THROW(m.push(Eigen::VectorXd::Zero(3), 0, 0, obs(0), false), std::invalid_argument);
}
