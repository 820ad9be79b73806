#include "fisherkit/agent/exploration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

using fisherkit::agent::EpsilonSchedule;

TEST(MultiplicativeDecay, PerStepMultipliesEveryStepDownToTheFloor) {
  auto e = EpsilonSchedule::multiplicative(1.0, 0.995, 0.02, false);
  EXPECT_DOUBLE_EQ(e.value(), 1.0);
  e.on_step();
  EXPECT_DOUBLE_EQ(e.value(), 0.995);
  e.on_step();
  EXPECT_DOUBLE_EQ(e.value(), 0.995 * 0.995);
  e.on_episode_end();  // episode ends do not decay a per-step schedule
  EXPECT_DOUBLE_EQ(e.value(), 0.995 * 0.995);
  // 0.995^k < 0.02 first at k = 781 (ngdqn.md §5: "about 780 steps").
  int k = 2;
  while (e.value() > 0.02) {
    e.on_step();
    ++k;
  }
  EXPECT_EQ(k, static_cast<int>(std::ceil(std::log(0.02) / std::log(0.995))));
  for (int i = 0; i < 100; ++i) e.on_step();
  EXPECT_DOUBLE_EQ(e.value(), 0.02);
}

TEST(MultiplicativeDecay, PerEpisodeIgnoresSteps) {
  auto e = EpsilonSchedule::multiplicative(1.0, 0.5, 0.2, true);
  for (int i = 0; i < 10; ++i) e.on_step();
  EXPECT_DOUBLE_EQ(e.value(), 1.0);
  e.on_episode_end();
  EXPECT_DOUBLE_EQ(e.value(), 0.5);
  e.on_episode_end();
  EXPECT_DOUBLE_EQ(e.value(), 0.25);
  e.on_episode_end();
  EXPECT_DOUBLE_EQ(e.value(), 0.2);
}

TEST(LinearSchedule, RampsLikeBaselinesAndStaysAtTheEnd) {
  // Baselines: value(t) = 1 + min(t / T, 1) (0.02 − 1).
  auto e = EpsilonSchedule::linear(1.0, 0.02, 100);
  EXPECT_DOUBLE_EQ(e.value(), 1.0);
  for (int t = 1; t <= 150; ++t) {
    e.on_step();
    const double expected = 1.0 + std::min(t / 100.0, 1.0) * (0.02 - 1.0);
    ASSERT_NEAR(e.value(), expected, 1e-15) << "t = " << t;
  }
  e.on_episode_end();
  EXPECT_DOUBLE_EQ(e.value(), 0.02);
}

TEST(EpsilonSchedule, SaveLoadContinuesIdentically) {
  auto a = EpsilonSchedule::linear(1.0, 0.1, 50);
  for (int i = 0; i < 20; ++i) a.on_step();
  std::stringstream ss;
  a.save(ss);
  auto b = EpsilonSchedule::linear(1.0, 0.1, 50);
  b.load(ss);
  for (int i = 0; i < 40; ++i) {
    a.on_step();
    b.on_step();
    ASSERT_EQ(a.value(), b.value());
  }
  auto other = EpsilonSchedule::multiplicative(1.0, 0.9, 0.1, false);
  std::stringstream s2;
  a.save(s2);
  EXPECT_THROW(other.load(s2), std::runtime_error);
}

namespace {

// A linear schedule of 50 steps saved after 20, with the bytes at `at` replaced by v. The layout:
// i32 kind, then start (offset 4), decay (12), final (20), i64 steps (28), i64 t (36), value (44).
template <class T>
std::string saved_with(std::size_t at, T v) {
  auto a = EpsilonSchedule::linear(1.0, 0.1, 50);
  for (int i = 0; i < 20; ++i) a.on_step();
  std::stringstream ss;
  a.save(ss);
  std::string bytes = ss.str();
  std::memcpy(bytes.data() + at, &v, sizeof v);
  return bytes;
}

void expect_load_refused(const std::string& bytes, const char* what) {
  auto b = EpsilonSchedule::linear(1.0, 0.1, 50);
  std::stringstream in(bytes);
  EXPECT_THROW(b.load(in), std::runtime_error) << what;
  EXPECT_DOUBLE_EQ(b.value(), 1.0) << what << ": the schedule changed";
}

}  // namespace

// A restored schedule is one the constructor would have built, with counts that can go on.
TEST(EpsilonSchedule, LoadRefusesWhatTheConstructorWouldAndNegativeCounts) {
  expect_load_refused(saved_with<double>(4, 1.5), "start 1.5");
  expect_load_refused(saved_with<double>(12, 0.0), "decay 0");
  expect_load_refused(saved_with<double>(20, -0.1), "final -0.1");
  expect_load_refused(saved_with<double>(44, std::numeric_limits<double>::quiet_NaN()),
                      "value NaN");
  expect_load_refused(saved_with<std::int64_t>(28, 0), "a linear ramp of 0 steps");
  expect_load_refused(saved_with<std::int64_t>(36, -1), "step count -1");
  expect_load_refused(saved_with<std::int64_t>(36, std::numeric_limits<std::int64_t>::max()),
                      "a step count that overflows on the next step");
  // The unpatched bytes load.
  auto b = EpsilonSchedule::linear(1.0, 0.1, 50);
  std::stringstream in(saved_with<double>(4, 1.0));
  b.load(in);
  EXPECT_NE(b.value(), 1.0);
}

TEST(EpsilonSchedule, RejectsOutOfRangeParameters) {
  EXPECT_THROW(EpsilonSchedule::multiplicative(1.5, 0.9, 0.1, false), std::invalid_argument);
  EXPECT_THROW(EpsilonSchedule::multiplicative(1.0, 0.0, 0.1, false), std::invalid_argument);
  EXPECT_THROW(EpsilonSchedule::linear(1.0, 0.1, 0), std::invalid_argument);
}
