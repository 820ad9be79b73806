#pragma once
// Descriptive statistics used in every summary. Quantiles are the linear interpolation between
// order statistics (Hyndman & Fan type 7, the default of numpy.quantile, pandas and R), so the
// numbers can be reproduced from the CSV files with one line of Python.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace fisherkit::analysis {

/// The name of the quantile definition, as written into every summary.
inline constexpr const char* kQuantileDefinition =
    "linear interpolation between order statistics (Hyndman & Fan type 7; numpy.quantile's and "
    "pandas' default)";

/// The p-quantile, p in [0, 1], of finite values. std::invalid_argument on an empty input, a
/// non-finite value or p outside [0, 1].
double quantile(std::span<const double> values, double p);
double median(std::span<const double> values);

/// Summary of the finite values of a sample; the others are counted in `non_finite` and left out.
/// With no finite value every statistic is NaN (written as null in JSON).
struct Summary {
  std::size_t count = 0;       ///< finite values summarised
  std::size_t non_finite = 0;  ///< NaN or infinite values left out
  double mean = 0.0;
  double min = 0.0;
  double q1 = 0.0;
  double median = 0.0;
  double q3 = 0.0;
  double max = 0.0;
  double iqr() const { return q3 - q1; }
};
Summary describe(std::span<const double> values);

/// Fraction of the finite values in [lo, hi]; NaN if there is none.
double fraction_within(std::span<const double> values, double lo, double hi);

/// Trailing moving average over `window` values: entry i is the mean of values[max(0,i-window+1)
/// .. i], so the first window-1 entries average what exists so far (as the paper's curves start
/// at the first update). Non-finite values are left out of the windows they fall in; a window with
/// no finite value gives NaN. std::invalid_argument if window is 0.
std::vector<double> moving_average(std::span<const double> values, std::size_t window);

/// Gym's score: the largest mean over every complete window of `window` consecutive values, the
/// last window included (values[n-window .. n-1]). Empty when there are fewer than `window`
/// values. std::invalid_argument if window is 0 or a value is not finite.
std::optional<double> best_window_average(std::span<const double> values, std::size_t window = 100);

}  // namespace fisherkit::analysis
