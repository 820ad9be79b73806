#pragma once
// Internal: how statistics appear in the JSON summaries.
#include <cmath>

#include <nlohmann/json.hpp>

#include "fisherkit/analysis/statistics.hpp"

namespace fisherkit::analysis::detail {

/// A number, or null when it is not finite (JSON has no NaN).
inline nlohmann::ordered_json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

inline nlohmann::ordered_json to_json(const Summary& s) {
  nlohmann::ordered_json j;
  j["count"] = s.count;
  j["non_finite"] = s.non_finite;
  j["median"] = number_or_null(s.median);
  j["q1"] = number_or_null(s.q1);
  j["q3"] = number_or_null(s.q3);
  j["iqr"] = number_or_null(s.iqr());
  j["mean"] = number_or_null(s.mean);
  j["min"] = number_or_null(s.min);
  j["max"] = number_or_null(s.max);
  return j;
}

/// A number read back from a summary: NaN for null.
inline double number_of(const nlohmann::ordered_json& j) {
  return j.is_number() ? j.get<double>() : std::nan("");
}

}  // namespace fisherkit::analysis::detail
