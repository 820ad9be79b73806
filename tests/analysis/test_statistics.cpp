#include "fisherkit/analysis/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace fa = fisherkit::analysis;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TEST(Quantile, InterpolatesLinearlyBetweenOrderStatisticsAsNumpyDoes) {
  const std::vector<double> four = {4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(fa::median(four), 2.5);
  EXPECT_DOUBLE_EQ(fa::quantile(four, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(fa::quantile(four, 0.75), 3.25);
  // numpy.quantile([7, 15, 36, 39, 40, 41], [.25, .5, .75]) == [20.25, 37.5, 39.75]
  const std::vector<double> six = {41, 7, 39, 15, 40, 36};
  EXPECT_DOUBLE_EQ(fa::quantile(six, 0.25), 20.25);
  EXPECT_DOUBLE_EQ(fa::median(six), 37.5);
  EXPECT_DOUBLE_EQ(fa::quantile(six, 0.75), 39.75);
}

TEST(Quantile, OddCountMedianIsTheMiddleValueAndEndsAreMinAndMax) {
  const std::vector<double> v = {3, 1, 2};
  EXPECT_DOUBLE_EQ(fa::median(v), 2.0);
  EXPECT_DOUBLE_EQ(fa::quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(fa::quantile(v, 1.0), 3.0);
  const std::vector<double> one = {5.5};
  EXPECT_DOUBLE_EQ(fa::quantile(one, 0.25), 5.5);
}

TEST(Quantile, RejectsEmptySamplesNonFiniteValuesAndBadProbabilities) {
  const std::vector<double> empty;
  EXPECT_THROW(fa::median(empty), std::invalid_argument);
  const std::vector<double> with_nan = {1, kNaN};
  EXPECT_THROW(fa::median(with_nan), std::invalid_argument);
  const std::vector<double> v = {1, 2};
  EXPECT_THROW(fa::quantile(v, -0.1), std::invalid_argument);
  EXPECT_THROW(fa::quantile(v, 1.5), std::invalid_argument);
  EXPECT_THROW(fa::quantile(v, kNaN), std::invalid_argument);
}

TEST(Describe, SummarisesFiniteValuesAndCountsTheOthers) {
  const std::vector<double> v = {4, kNaN, 1, std::numeric_limits<double>::infinity(), 3, 2};
  const auto s = fa::describe(v);
  EXPECT_EQ(s.count, 4u);
  EXPECT_EQ(s.non_finite, 2u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.q1, 1.75);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.q3, 3.25);
  EXPECT_DOUBLE_EQ(s.iqr(), 1.5);
}

TEST(Describe, WithNoFiniteValueEveryStatisticIsNaN) {
  const std::vector<double> v = {kNaN};
  const auto s = fa::describe(v);
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.non_finite, 1u);
  EXPECT_TRUE(std::isnan(s.median));
  EXPECT_TRUE(std::isnan(s.mean));
}

TEST(FractionWithin, CountsTheClosedIntervalOverFiniteValues) {
  const std::vector<double> v = {0.05, 0.07, 0.10, 0.11, kNaN};
  EXPECT_DOUBLE_EQ(fa::fraction_within(v, 0.05, 0.10), 0.75);
  const std::vector<double> none = {kNaN};
  EXPECT_TRUE(std::isnan(fa::fraction_within(none, 0, 1)));
}

TEST(MovingAverage, IsTrailingAndAveragesWhatExistsBeforeTheFirstFullWindow) {
  const std::vector<double> v = {1, 2, 3, 4, 5};
  const auto ma = fa::moving_average(v, 2);
  const std::vector<double> expected = {1, 1.5, 2.5, 3.5, 4.5};
  ASSERT_EQ(ma.size(), expected.size());
  for (std::size_t i = 0; i < ma.size(); ++i) EXPECT_DOUBLE_EQ(ma[i], expected[i]) << i;
  const auto wide = fa::moving_average(v, 100);
  EXPECT_DOUBLE_EQ(wide[2], 2.0);
  EXPECT_DOUBLE_EQ(wide[4], 3.0);
}

TEST(MovingAverage, LeavesNonFiniteValuesOutOfTheirWindows) {
  const std::vector<double> v = {2, kNaN, 4, kNaN, kNaN};
  const auto ma = fa::moving_average(v, 2);
  EXPECT_DOUBLE_EQ(ma[0], 2.0);
  EXPECT_DOUBLE_EQ(ma[1], 2.0);
  EXPECT_DOUBLE_EQ(ma[2], 4.0);
  EXPECT_DOUBLE_EQ(ma[3], 4.0);
  EXPECT_TRUE(std::isnan(ma[4]));
  EXPECT_THROW(fa::moving_average(v, 0), std::invalid_argument);
}

TEST(MovingAverage, MatchesADirectWindowMeanOverALongSeries) {
  std::vector<double> v(1000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(0.01 * static_cast<double>(i)) * 100;
  const auto ma = fa::moving_average(v, 100);
  for (std::size_t i : {99u, 500u, 999u}) {
    const double direct = std::accumulate(v.begin() + static_cast<long>(i) - 99,
                                          v.begin() + static_cast<long>(i) + 1, 0.0) /
                          100.0;
    EXPECT_NEAR(ma[i], direct, 1e-9) << i;
  }
}

TEST(BestWindowAverage, IncludesTheLastWindow) {
  // Returns 1..150: the best window is the last one, episodes 51..150 (mean 100.5). The
  // off-by-one of Baselines' calc_avg.py would stop at episodes 50..149 (99.5).
  std::vector<double> returns(150);
  std::iota(returns.begin(), returns.end(), 1.0);
  const auto best = fa::best_window_average(returns);
  ASSERT_TRUE(best.has_value());
  EXPECT_DOUBLE_EQ(*best, 100.5);
  const std::vector<double> small = {0, 0, 0, 10};
  EXPECT_DOUBLE_EQ(*fa::best_window_average(small, 2), 5.0);
}

TEST(BestWindowAverage, TakesTheLargestWindowAnywhere) {
  std::vector<double> returns(300, 10.0);
  for (std::size_t i = 100; i < 200; ++i) returns[i] = 200.0;
  EXPECT_DOUBLE_EQ(*fa::best_window_average(returns), 200.0);
}

TEST(BestWindowAverage, ExactlyOneWindowIsTheMeanAndFewerEpisodesHaveNoScore) {
  std::vector<double> hundred(100, 3.0);
  hundred[0] = 103.0;
  EXPECT_DOUBLE_EQ(*fa::best_window_average(hundred), 4.0);
  const std::vector<double> ninety_nine(99, 200.0);
  EXPECT_FALSE(fa::best_window_average(ninety_nine).has_value());
  const std::vector<double> none;
  EXPECT_FALSE(fa::best_window_average(none).has_value());
}

TEST(BestWindowAverage, RejectsZeroWindowsAndNonFiniteReturns) {
  const std::vector<double> v = {1, 2};
  EXPECT_THROW(fa::best_window_average(v, 0), std::invalid_argument);
  const std::vector<double> bad = {1, kNaN};
  EXPECT_THROW(fa::best_window_average(bad, 1), std::invalid_argument);
}
