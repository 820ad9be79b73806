#pragma once
// Internal: colours shared by the figures, so a method or preset keeps its colour everywhere.
#include <cstddef>
#include <string>
#include <vector>

namespace fisherkit::analysis::detail {

inline std::string series_colour(std::size_t index) {
  static const std::vector<std::string> colours = {"1f77b4", "ff7f0e", "2ca02c", "d62728",
                                                   "9467bd", "8c564b", "e377c2", "7f7f7f",
                                                   "bcbd22", "17becf"};
  return colours[index % colours.size()];
}

/// "#RRGGBB" for lines.
inline std::string solid(std::size_t index) {
  return "\"#" + series_colour(index) + "\"";
}

/// "#AARRGGBB" (gnuplot's alpha-first form) for raw points and bands drawn under the lines.
inline std::string faint(std::size_t index, const char* alpha = "b0") {
  return "\"#" + std::string(alpha) + series_colour(index) + "\"";
}

}  // namespace fisherkit::analysis::detail
