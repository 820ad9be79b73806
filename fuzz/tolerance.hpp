#pragma once
// The agent's readers are being restructured elsewhere, so their fuzz targets report rather than
// fix. Strict (the default) aborts on any exception the reader does not document, so libFuzzer
// keeps the input; FISHERKIT_FUZZ_TOLERATE=1 in the environment counts such exceptions as
// refusals (printed once per kind), so CI's short runs still catch memory errors and undefined
// behaviour while the reported issues are open. See fuzz/README.md.
#include "fisherkit/agent/config.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <set>
#include <string>
#include <typeinfo>

namespace fisherkit::fuzz {

inline bool tolerant() {
  static const bool on = [] {
    const char* v = std::getenv("FISHERKIT_FUZZ_TOLERATE");
    return v != nullptr && std::strcmp(v, "1") == 0;
  }();
  return on;
}

/// Called from a catch (const std::exception&) block for an undocumented exception.
inline void undocumented(const std::exception& e, const char* reader) {
  if (!tolerant()) {
    std::fprintf(stderr, "%s threw an undocumented %s: %s\n", reader, typeid(e).name(), e.what());
    std::abort();
  }
  static std::set<std::string> seen;
  if (seen.insert(typeid(e).name()).second)
    std::fprintf(stderr, "tolerated (reported issue): %s threw %s: %s\n", reader, typeid(e).name(),
                 e.what());
}

/// Known issue A (reported, open): agent::config_from_json reads integer fields with nlohmann's
/// get<int>() / get<std::uint64_t>(), which casts a JSON float unchecked: {"episodes": 1e10} or
/// {"seed": -1.5} is undefined behaviour (UBSan float-cast-overflow). A tolerant run skips such
/// configurations; this returns true for them.
inline bool known_float_cast_issue(const nlohmann::json& j) {
  if (!j.is_object()) return false;
  const nlohmann::json reference = agent::to_json(agent::Config{});
  const auto bad = [](const nlohmann::json& v, bool unsigned_field) {
    if (!v.is_number_float()) return false;
    const double x = v.get<double>();
    return unsigned_field ? !(x > -1.0 && x < 18446744073709551616.0)
                          : !(x > -2147483649.0 && x < 2147483648.0);
  };
  for (const auto& [key, value] : j.items()) {
    if (!reference.contains(key)) continue;
    const auto& ref = reference[key];
    if (ref.is_number_integer() || ref.is_number_unsigned()) {
      if (bad(value, ref.is_number_unsigned())) return true;
    } else if (ref.is_array() && value.is_array()) {
      for (const auto& e : value)
        if (bad(e, false)) return true;
    }
  }
  return false;
}

}  // namespace fisherkit::fuzz
