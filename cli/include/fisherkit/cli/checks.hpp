#pragma once
// CLI11 checks whose messages state the rule and quote the text given: "--every: must be an
// integer >= 1, not '0'". CLI11's own PositiveNumber says "Value 0 not in range 0.000000 to
// 179769313486231570814527…" for 0, and the same for text that is not a number at all.

#include <CLI/CLI.hpp>

#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace fisherkit::cli {

namespace detail {

/// The whole text as a double (strtod's forms, "inf" and "nan" among them); false otherwise.
inline bool parse_number(const std::string& text, double& value) {
  try {
    std::size_t used = 0;
    value = std::stod(text, &used);
    return used == text.size();
  } catch (const std::exception&) {  // not a number, or out of double's range
    return false;
  }
}

/// The whole text as an integer of type T in decimal digits (from_chars: a leading '-' for signed
/// T only, no '+', no spaces); false otherwise, or when it does not fit in T.
template <class T>
bool parse_integer(const std::string& text, T& value) {
  const char* end = text.data() + text.size();
  const auto [at, error] = std::from_chars(text.data(), end, value);
  return error == std::errc() && at == end && !text.empty();
}

}  // namespace detail

/// A number inside `range`: anything with `bool contains(double)` and `std::string describe()`
/// ("in (0, 1)", ">= 1"), such as the settings tables' solvers::Interval, so that an option and
/// the setting it feeds state one rule.
template <class Range>
CLI::Validator in_range(const Range& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        double v = 0;
        if (detail::parse_number(text, v) && range.contains(v)) return "";
        return "must be a number " + range.describe() + ", not '" + text + "'";
      },
      range.describe());
}

namespace detail {

/// A finite number that `accept` takes, else "must be a finite number RULE, not 'TEXT'".
template <class Accept>
CLI::Validator finite_number(Accept accept, const std::string& rule) {
  return CLI::Validator(
      [accept, rule](std::string& text) -> std::string {
        double v = 0;
        if (parse_number(text, v) && std::isfinite(v) && accept(v)) return "";
        return "must be a finite number " + rule + ", not '" + text + "'";
      },
      rule);
}

}  // namespace detail

/// A finite number > 0.
inline CLI::Validator positive_number() {
  return detail::finite_number([](double v) { return v > 0; }, "> 0");
}

/// A finite number >= 0.
inline CLI::Validator non_negative_number() {
  return detail::finite_number([](double v) { return v >= 0; }, ">= 0");
}

/// An integer in [min, max] written in decimal digits (an optional leading '-'): "1.5", "1e3"
/// and "12abc" are refused. `max` defaults to the largest int, the type most options hold.
inline CLI::Validator integer_at_least(long long min, long long max = INT_MAX) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        long long v = 0;
        const bool whole = detail::parse_integer(text, v);
        if (whole && v >= min && v <= max) return "";
        std::string rule = "must be an integer >= " + std::to_string(min);
        if (whole && v > max) rule += " and <= " + std::to_string(max);
        return rule + ", not '" + text + "'";
      },
      ">= " + std::to_string(min));
}

/// A seed: an integer in [0, 2^64) in decimal digits. CLI11 itself reads "-1" into a
/// std::uint64_t as 2^64 - 1, a different run from the one asked for without a word.
inline CLI::Validator seed_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        if (detail::parse_integer(text, v)) return "";
        return "must be an integer in [0, 2^64), not '" + text + "'";
      },
      "in [0, 2^64)");
}

}  // namespace fisherkit::cli
