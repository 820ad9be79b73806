#include "fisherkit/agent/episode_log.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

using namespace fisherkit::agent;

TEST(BestWindowAverage, IsNullBeforeAFullWindow) {
  std::vector<double> r(99, 200.0);
  EXPECT_FALSE(best_window_average(r).has_value());
  r.push_back(200.0);
  ASSERT_TRUE(best_window_average(r).has_value());
  EXPECT_DOUBLE_EQ(*best_window_average(r), 200.0);
}

TEST(BestWindowAverage, IncludesTheLastWindow) {
  // Rising returns: the best window is the last one (baselines' calc_avg.py would miss it).
  std::vector<double> r(150);
  std::iota(r.begin(), r.end(), 0.0);
  EXPECT_DOUBLE_EQ(*best_window_average(r), (50.0 + 149.0) / 2);
}

TEST(BestWindowAverage, FindsAnInteriorBestWindow) {
  std::vector<double> r(300, 10.0);
  for (int i = 120; i < 220; ++i) r[i] = 200.0;
  EXPECT_DOUBLE_EQ(*best_window_average(r), 200.0);
  EXPECT_DOUBLE_EQ(*best_window_average({1, 2, 3, 4}, 2), 3.5);
}

TEST(BestWindowAverage, IncrementalMatchesBruteForce) {
  std::vector<double> r;
  BestWindowAverage b(100);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-100, 200);
  for (int i = 0; i < 1000; ++i) {
    r.push_back(u(rng));
    b.push(r.back());
  }
  double best = -1e300;
  for (std::size_t i = 0; i + 100 <= r.size(); ++i)
    best = std::max(best, std::accumulate(r.begin() + i, r.begin() + i + 100, 0.0) / 100);
  EXPECT_NEAR(*b.best(), best, 1e-9);
}

TEST(EpisodeCsv, HasTheDocumentedColumnsAndRoundTripPrecision) {
  EXPECT_STREQ(episodes_csv_header(),
               "episode,steps,return,epsilon,learning_rate,damping,solver_iterations,"
               "solve_seconds,wall_seconds");
  EpisodeRecord r;
  r.episode = 3;
  r.steps = 17;
  r.ret = 17.0;
  r.epsilon = 0.1 + 0.2;
  EXPECT_EQ(to_csv_line(r).substr(0, 30), "3,17,17,0.30000000000000004,0,");
  const fisherkit::test_support::ScratchFolder scratch("agent");
  const auto path = scratch / "episodes.csv";
  {
    EpisodeCsvWriter w(path.string(), {r});
    r.episode = 4;
    w.append(r);
    // Flushed per row: readable while the writer is still open.
    std::ifstream in(path);
    std::string line;
    int lines = 0;
    while (std::getline(in, line)) ++lines;
    EXPECT_EQ(lines, 3);
  }
}

// One table defines the record's fields; the CSV header and rows and the checkpoint read it.
TEST(EpisodeFields, TheTableListsEveryFieldOnceInTheRecordsOrder) {
  std::vector<std::string> names, csv, timing;
  std::size_t bytes = 0;
  for_each_episode_field([&](const auto& f) {
    names.push_back(f.name);
    if (f.csv) csv.push_back(f.name);
    if (f.timing) timing.push_back(f.name);
    bytes += sizeof(typename std::decay_t<decltype(f)>::type);
  });
  EXPECT_EQ(names, (std::vector<std::string>{"episode", "steps", "return", "epsilon",
                                             "learning_rate", "damping", "solver_iterations",
                                             "solve_seconds", "wall_seconds", "updates"}));
  EXPECT_EQ(timing, (std::vector<std::string>{"solve_seconds", "wall_seconds"}));
  std::string header;
  for (const auto& n : csv) header += (header.empty() ? "" : ",") + n;
  EXPECT_EQ(header, episodes_csv_header());
  // The checkpoint's record: i64, i32, seven doubles, i64 (agent/README.md, version 1).
  EXPECT_EQ(bytes, 8u + 4u + 7u * 8u + 8u);
  // Each member once: writing each field's index into a record touches them all.
  EpisodeRecord r;
  int i = 0;
  for_each_episode_field([&](const auto& f) { r.*f.member = ++i; });
  EXPECT_EQ(r.episode, 1);
  EXPECT_EQ(r.steps, 2);
  EXPECT_EQ(r.ret, 3);
  EXPECT_EQ(r.epsilon, 4);
  EXPECT_EQ(r.learning_rate, 5);
  EXPECT_EQ(r.damping, 6);
  EXPECT_EQ(r.solver_iterations, 7);
  EXPECT_EQ(r.solve_seconds, 8);
  EXPECT_EQ(r.wall_seconds, 9);
  EXPECT_EQ(r.updates, 10);
}

// The rows are what episodes.csv always held: %lld, %d, then %.17g for every double.
TEST(EpisodeCsv, RowsKeepTheDocumentedFormatForAnyValues) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int k = 0; k < 200; ++k) {
    EpisodeRecord r;
    r.episode = static_cast<std::int64_t>(rng() >> 1);
    r.steps = static_cast<int>(rng() % 100000) - 50000;
    r.ret = u(rng);
    r.epsilon = u(rng) * 1e-300;
    r.learning_rate = k % 7 == 0 ? 0.0 : u(rng) / 3;
    r.damping = k % 5 == 0 ? std::numeric_limits<double>::infinity() : u(rng) * 1e200;
    r.solver_iterations = k;
    r.solve_seconds = u(rng) * 1e-9;
    r.wall_seconds = -u(rng);
    r.updates = k;
    char expected[512];
    std::snprintf(expected, sizeof expected, "%lld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                  static_cast<long long>(r.episode), r.steps, r.ret, r.epsilon, r.learning_rate,
                  r.damping, r.solver_iterations, r.solve_seconds, r.wall_seconds);
    EXPECT_EQ(to_csv_line(r), expected);
  }
}
