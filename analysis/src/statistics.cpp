#include "fisherkit/analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fisherkit::analysis {
namespace {

double sorted_quantile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

double quantile(std::span<const double> values, double p) {
  if (values.empty()) throw std::invalid_argument("quantile: empty sample");
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("quantile: p must be in [0, 1]");
  std::vector<double> sorted(values.begin(), values.end());
  for (double v : sorted) {
    if (!std::isfinite(v)) throw std::invalid_argument("quantile: non-finite value in sample");
  }
  std::sort(sorted.begin(), sorted.end());
  return sorted_quantile(sorted, p);
}

double median(std::span<const double> values) {
  return quantile(values, 0.5);
}

Summary describe(std::span<const double> values) {
  Summary s;
  std::vector<double> finite;
  finite.reserve(values.size());
  for (double v : values) {
    if (std::isfinite(v)) {
      finite.push_back(v);
    } else {
      ++s.non_finite;
    }
  }
  s.count = finite.size();
  if (finite.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mean = s.min = s.q1 = s.median = s.q3 = s.max = nan;
    return s;
  }
  std::sort(finite.begin(), finite.end());
  double sum = 0.0;
  for (double v : finite) sum += v;
  s.mean = sum / static_cast<double>(finite.size());
  s.min = finite.front();
  s.max = finite.back();
  s.q1 = sorted_quantile(finite, 0.25);
  s.median = sorted_quantile(finite, 0.5);
  s.q3 = sorted_quantile(finite, 0.75);
  return s;
}

double fraction_within(std::span<const double> values, double lo, double hi) {
  std::size_t finite = 0;
  std::size_t inside = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++finite;
    if (v >= lo && v <= hi) ++inside;
  }
  if (finite == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(inside) / static_cast<double>(finite);
}

std::vector<double> moving_average(std::span<const double> values, std::size_t window) {
  if (window == 0) throw std::invalid_argument("moving_average: window must be positive");
  std::vector<double> out(values.size());
  // Running sums over finite values only; recomputing each window would be O(n·window).
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) {
      sum += values[i];
      ++count;
    }
    if (i >= window && std::isfinite(values[i - window])) {
      sum -= values[i - window];
      --count;
    }
    out[i] =
        count == 0 ? std::numeric_limits<double>::quiet_NaN() : sum / static_cast<double>(count);
  }
  return out;
}

std::optional<double> best_window_average(std::span<const double> values, std::size_t window) {
  if (window == 0) throw std::invalid_argument("best_window_average: window must be positive");
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument("best_window_average: non-finite value");
  }
  if (values.size() < window) return std::nullopt;
  // Each window summed afresh: exact and order-independent, and n·window is small here.
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t start = 0; start + window <= values.size(); ++start) {
    double sum = 0.0;
    for (std::size_t i = start; i < start + window; ++i) sum += values[i];
    best = std::max(best, sum / static_cast<double>(window));
  }
  return best;
}

}  // namespace fisherkit::analysis
