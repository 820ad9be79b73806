#include "fisherkit/agent/episode_log.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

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
