#pragma once
// JSON and `key=value` forms of a settings table (field_table.hpp), for the tools and libraries
// that serialise settings (config.json, run.json). Needs nlohmann-json; the solvers themselves do
// not, so this header is separate.

#include "fisherkit/solvers/field_table.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fisherkit::solvers {
namespace detail {

template <class T>
nlohmann::json value_to_json(const T& v) {
  if constexpr (NamedEnum<T>) {
    return std::string(enum_name(v));
  } else if constexpr (is_optional<T>::value) {
    return v ? value_to_json(*v) : nlohmann::json();
  } else {
    return v;
  }
}

template <class T>
T value_from_json(const nlohmann::json& j, std::string_view key) {
  if constexpr (NamedEnum<T>) {
    if (!j.is_string())
      throw std::invalid_argument("field '" + std::string(key) + "': wrong type (" + j.dump() +
                                  ")");
    const auto e = enum_from_name<T>(j.get<std::string>());
    if (!e)
      throw std::invalid_argument("field '" + std::string(key) + "': unknown value '" +
                                  j.get<std::string>() + "' (known: " + enum_choices<T>() + ")");
    return *e;
  } else if constexpr (is_optional<T>::value) {
    if (j.is_null()) return std::nullopt;
    return value_from_json<typename T::value_type>(j, key);
  } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // nlohmann converts a float or an out-of-range integer unchecked (undefined behaviour).
    auto wrong = [&] {
      return std::invalid_argument("field '" + std::string(key) + "': wrong type (" + j.dump() +
                                   ")");
    };
    if (j.is_number_unsigned()) {
      const auto v = j.get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) throw wrong();
      return static_cast<T>(v);
    }
    if (!j.is_number_integer()) throw wrong();
    const auto v = j.get<std::int64_t>();
    if (std::is_unsigned_v<T> && v < 0) throw wrong();
    if constexpr (std::is_signed_v<T>) {
      if (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
          v > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
        throw wrong();
    }
    return static_cast<T>(v);
  } else if constexpr (is_vector<T>::value) {
    if (!j.is_array())
      throw std::invalid_argument("field '" + std::string(key) + "': wrong type (" + j.dump() +
                                  ")");
    T out;
    for (const auto& e : j) out.push_back(value_from_json<typename T::value_type>(e, key));
    return out;
  } else {
    try {
      return j.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw std::invalid_argument("field '" + std::string(key) + "': wrong type (" + j.dump() +
                                  ")");
    }
  }
}

template <class T>
T parse_number(std::string_view key, const std::string& text, const char* expected) {
  auto fail = [&] {
    return std::invalid_argument("override '" + std::string(key) + "=" + text + "': " + expected);
  };
  std::size_t used = 0;
  T v{};
  try {
    if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>(std::stod(text, &used));
    } else {
      const long long x = std::stoll(text, &used);
      if (std::is_unsigned_v<T> && x < 0)
        throw std::invalid_argument("override '" + std::string(key) + "=" + text +
                                    "': expected a non-negative integer");
      v = static_cast<T>(x);
    }
  } catch (const std::invalid_argument& e) {
    if (std::string_view(e.what()).starts_with("override")) throw;
    throw fail();
  } catch (const std::out_of_range&) {
    throw fail();
  }
  if (used != text.size()) throw fail();
  return v;
}

template <class T>
T value_from_text(std::string_view key, const std::string& text) {
  if constexpr (std::is_same_v<T, std::string>) {
    return text;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "1" || text == "yes") return true;
    if (text == "false" || text == "0" || text == "no") return false;
    throw std::invalid_argument("override '" + std::string(key) + "=" + text +
                                "': expected true or false");
  } else if constexpr (NamedEnum<T>) {
    return value_from_json<T>(nlohmann::json(text), key);
  } else if constexpr (is_optional<T>::value) {
    if (text == "null" || text == "none" || text.empty()) return std::nullopt;
    return value_from_text<typename T::value_type>(key, text);
  } else if constexpr (is_vector<T>::value) {
    using E = typename T::value_type;
    std::string body = text;
    if (!body.empty() && body.front() == '[' && body.back() == ']')
      body = body.substr(1, body.size() - 2);
    const char* expected = std::is_integral_v<E> ? "expected a list of integers like 64,64"
                                                 : "expected a list of numbers like 1e-2,1e-4";
    T out;
    std::stringstream ss(body);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        out.push_back(parse_number<E>(key, item, expected));
      } catch (const std::invalid_argument&) {
        throw std::invalid_argument("override '" + std::string(key) + "=" + text +
                                    "': " + expected);
      }
    }
    return out;
  } else if constexpr (std::is_floating_point_v<T>) {
    return parse_number<T>(key, text, "expected a number");
  } else {
    return parse_number<T>(key, text, "expected an integer");
  }
}

}  // namespace detail

/// Writes every field of s into the JSON object j (nlohmann::json or ordered_json).
template <HasFields S, class Json>
void fields_to_json(const S& s, Json& j) {
  for_each_field<S>(
      [&](const auto& f) { j[std::string(f.name)] = detail::value_to_json(s.*(f.member)); });
}

/// Reads every field of S from j: a missing field or a value of the wrong type throws
/// std::invalid_argument naming it. Keys that are not fields are not looked at (see
/// unknown_keys).
template <HasFields S>
void fields_from_json(const nlohmann::json& j, S& s) {
  for_each_field<S>([&](const auto& f) {
    using T = std::decay_t<decltype(s.*(f.member))>;
    const std::string key(f.name);
    if (!j.contains(key)) throw std::invalid_argument("missing field '" + key + "'");
    s.*(f.member) = detail::value_from_json<T>(j.at(key), f.name);
  });
}

template <HasFields S>
bool has_field(std::string_view name) {
  bool found = false;
  for_each_field<S>([&](const auto& f) { found = found || f.name == name; });
  return found;
}

template <HasFields S>
std::vector<std::string> field_names() {
  std::vector<std::string> names;
  for_each_field<S>([&](const auto& f) { names.emplace_back(f.name); });
  return names;
}

/// Sets the field `key` from its text form (numbers, true/false, enumeration names, lists as
/// "64,64" or "[64,64]"). Returns false when S has no such field; malformed text throws
/// std::invalid_argument ("override 'key=text': expected …"). Ranges are not checked here.
template <HasFields S>
bool assign_field(S& s, std::string_view key, const std::string& text) {
  bool found = false;
  for_each_field<S>([&](const auto& f) {
    if (found || f.name != key) return;
    using T = std::decay_t<decltype(s.*(f.member))>;
    s.*(f.member) = detail::value_from_text<T>(key, text);
    found = true;
  });
  return found;
}

/// One line per field: "name (default D, range R): doc", for --help texts and documentation.
template <HasFields S>
std::string describe_fields(const S& defaults = S{}) {
  std::string out;
  for_each_field<S>([&](const auto& f) {
    out += "  " + std::string(f.name) + " = " + detail::value_to_json(defaults.*(f.member)).dump();
    const std::string range = f.range.describe();
    using T = std::decay_t<decltype(defaults.*(f.member))>;
    if (!range.empty() && !std::is_same_v<T, bool> && !NamedEnum<T>) out += "  (" + range + ")";
    if constexpr (NamedEnum<T>) out += "  (one of " + enum_choices<T>() + ")";
    out += "\n      " + std::string(f.doc) + "\n";
  });
  return out;
}

}  // namespace fisherkit::solvers
