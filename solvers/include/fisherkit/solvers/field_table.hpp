#pragma once
// Settings defined once: a settings struct keeps its defaults as in-class initialisers and lists
// its fields in `static constexpr auto fields()`, each with its name (as serialised and as a
// `--set` key), its allowed range and its documentation. Validation, serialisation
// (field_table_json.hpp), overrides and help text all read that one table, so a setting cannot
// be spelt, bounded or documented differently in two places.
//
//   struct KrylovSettings {
//     double rtol = 1e-4;
//     int maxit = 50;
//     static constexpr auto fields() {
//       return std::tuple{field("rtol", &KrylovSettings::rtol, open(0, 1), "relative tolerance"),
//                         field("maxit", &KrylovSettings::maxit, at_least(1), "iteration cap")};
//     }
//   };

#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace fisherkit::solvers {

/// The range of a numeric field (or of every element of a numeric list): an interval with open
/// or closed ends. Doubles must also be finite.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  constexpr bool contains(double x) const {
    if (x != x) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    if (hi_open ? !(x < hi) : !(x <= hi)) return false;
    return true;
  }
  constexpr bool bounded_below() const { return lo > -std::numeric_limits<double>::infinity(); }
  constexpr bool bounded_above() const { return hi < std::numeric_limits<double>::infinity(); }
  /// "in (0, 1)", ">= 1", "> 0", or "" when unbounded.
  std::string describe() const {
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.15g", v);
      return std::string(buf);
    };
    if (bounded_below() && bounded_above())
      return std::string("in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
             (hi_open ? ")" : "]");
    if (bounded_below()) return (lo_open ? "> " : ">= ") + num(lo);
    if (bounded_above()) return (hi_open ? "< " : "<= ") + num(hi);
    return "";
  }
};

constexpr Interval unbounded() {
  return {};
}
constexpr Interval at_least(double lo) {
  return {lo, std::numeric_limits<double>::infinity()};
}
constexpr Interval greater_than(double lo) {
  return {lo, std::numeric_limits<double>::infinity(), true, false};
}
constexpr Interval closed(double lo, double hi) {
  return {lo, hi};
}
constexpr Interval open(double lo, double hi) {
  return {lo, hi, true, true};
}
constexpr Interval closed_open(double lo, double hi) {
  return {lo, hi, false, true};
}
constexpr Interval open_closed(double lo, double hi) {
  return {lo, hi, true, false};
}

/// Names of an enumeration's values, for serialisation and messages: specialise with
/// `static constexpr std::pair<E, std::string_view> values[] = {...};`.
template <class E>
struct EnumNames;

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::values;
};

template <NamedEnum E>
constexpr std::string_view enum_name(E e) {
  for (const auto& [v, name] : EnumNames<E>::values)
    if (v == e) return name;
  return "unknown";
}

template <NamedEnum E>
std::string enum_choices() {
  std::string known;
  for (const auto& [v, name] : EnumNames<E>::values)
    known += (known.empty() ? "" : ", ") + std::string(name);
  return known;
}

template <NamedEnum E>
constexpr std::optional<E> enum_from_name(std::string_view name) {
  for (const auto& [v, n] : EnumNames<E>::values)
    if (n == name) return v;
  return std::nullopt;
}

/// One row of a settings table.
template <class S, class T>
struct Field {
  using Struct = S;
  using Type = T;
  std::string_view name;
  T S::*member;
  Interval range;  ///< numeric fields and numeric lists; ignored for the others
  std::string_view doc;
};

template <class S, class T>
constexpr Field<S, T> field(std::string_view name, T S::*member, Interval range,
                            std::string_view doc) {
  return {name, member, range, doc};
}
template <class S, class T>
constexpr Field<S, T> field(std::string_view name, T S::*member, std::string_view doc) {
  return {name, member, unbounded(), doc};
}

template <class S>
concept HasFields = requires {
  S::fields();
};

/// Calls f(field) for every row of S's table, in order.
template <HasFields S, class F>
constexpr void for_each_field(F&& f) {
  std::apply([&](const auto&... row) { (f(row), ...); }, S::fields());
}

namespace detail {
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

template <class T>
bool in_range(const T& v, const Interval& r) {
  if constexpr (std::is_same_v<T, bool> || std::is_enum_v<T> || std::is_same_v<T, std::string>) {
    return true;
  } else if constexpr (std::is_arithmetic_v<T>) {
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v)) return false;
    }
    return r.contains(static_cast<double>(v));
  } else if constexpr (is_optional<T>::value) {
    return !v || in_range(*v, r);
  } else if constexpr (is_vector<T>::value) {
    for (const auto& x : v)
      if (!in_range(x, r)) return false;
    return true;
  } else {
    return true;
  }
}
}  // namespace detail

/// One message per field outside its range ("rtol must be in (0, 1)"), with `prefix` before
/// each name (e.g. "solver_").
template <HasFields S>
std::vector<std::string> range_errors(const S& s, std::string_view prefix = "") {
  std::vector<std::string> errors;
  for_each_field<S>([&](const auto& f) {
    const auto& value = s.*(f.member);
    if (!detail::in_range(value, f.range)) {
      using T = std::decay_t<decltype(value)>;
      std::string what = std::string(prefix) + std::string(f.name);
      what += detail::is_vector<T>::value ? " entries must be " : " must be ";
      // A bounded interval already excludes infinities; a half-line does not say so itself.
      const bool half_line = !(f.range.bounded_below() && f.range.bounded_above());
      if (std::is_floating_point_v<T> && half_line) what += "finite and ";
      errors.push_back(what + f.range.describe());
    }
  });
  return errors;
}

}  // namespace fisherkit::solvers
