#include "fisherkit/sweep/spec.hpp"

#include "fisherkit/agent/config.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <set>

namespace fisherkit::sweep {
namespace {

using nlohmann::json;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string joined_problems(const std::vector<std::string>& problems) {
  std::string s = problems.size() == 1 ? "" : std::to_string(problems.size()) + " problems: ";
  for (std::size_t i = 0; i < problems.size(); ++i) s += (i ? "; " : "") + problems[i];
  return s;
}

bool contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Keys that are axes of the spec itself, never overrides.
const std::map<std::string, std::string> kReserved = {
    {"preset", "use \"presets\""},
    {"env", "use \"envs\""},
    {"seed", "use \"seeds\""},
    {"episodes", "use \"episodes\" at the spec's (or a part's) top level"}};

struct Checker {
  std::vector<std::string> problems;
  void add(const std::string& p) { problems.push_back(p); }

  static bool is_integer(const json& v) { return v.is_number_integer() || v.is_number_unsigned(); }

  std::optional<std::int64_t> integer(const json& v, const std::string& where, std::int64_t min) {
    if (!is_integer(v)) {
      add(where + ": expected an integer, got " + v.dump());
      return std::nullopt;
    }
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      add(where + ": " + v.dump() + " is too large");
      return std::nullopt;
    }
    const auto x = v.get<std::int64_t>();
    if (x < min || x > std::numeric_limits<int>::max()) {
      add(where + ": " + v.dump() + " is out of range (must be >= " + std::to_string(min) + ")");
      return std::nullopt;
    }
    return x;
  }

  std::vector<std::string> names(const json& v, const std::string& where,
                                 const std::vector<std::string>& known, const char* what) {
    std::vector<std::string> out;
    if (!v.is_array() || v.empty()) {
      add(where + ": expected a non-empty list of " + what + " names, got " + v.dump());
      return out;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!v[i].is_string()) {
        add(at + ": expected a string, got " + v[i].dump());
        continue;
      }
      const auto name = v[i].get<std::string>();
      if (!contains(known, name)) {
        add(at + ": unknown " + what + " '" + name + "' (known: " + join(known) + ")");
      } else if (contains(out, name)) {
        add(at + ": '" + name + "' is listed twice");
      } else {
        out.push_back(name);
      }
    }
    return out;
  }

  std::vector<std::uint64_t> seeds(const json& v, const std::string& where) {
    std::vector<std::uint64_t> out;
    if (!v.is_array() || v.empty()) {
      add(where + ": expected a non-empty list of non-negative integers, got " + v.dump());
      return out;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!is_integer(v[i]) || (v[i].is_number_integer() && v[i].get<std::int64_t>() < 0)) {
        add(at + ": expected a non-negative integer, got " + v[i].dump());
        continue;
      }
      const auto s = v[i].get<std::uint64_t>();
      if (std::find(out.begin(), out.end(), s) != out.end()) {
        add(at + ": seed " + std::to_string(s) + " is listed twice");
      } else {
        out.push_back(s);
      }
    }
    return out;
  }

  // A positive integer for every run, or an object of them per environment ("episodes",
  // "time_budget").
  void per_env_integer(const json& v, const std::string& where, std::optional<int>& all,
                       std::map<std::string, int>& by_env) {
    if (v.is_object()) {
      if (v.empty()) add(where + ": an empty object (give a number or one per environment)");
      all.reset();
      by_env.clear();
      for (const auto& [env, n] : v.items()) {
        if (!contains(agent::preset_envs(), env)) {
          add(where + ": unknown environment '" + env + "' (known: " + join(agent::preset_envs()) +
              ")");
          continue;
        }
        if (const auto x = integer(n, where + "." + env, 1)) by_env[env] = int(*x);
      }
      return;
    }
    if (const auto x = integer(v, where, 1)) {
      all = static_cast<int>(*x);
      by_env.clear();
    }
  }

  // A value of an override: a number, a boolean, a string or a list of integers (hidden_layers).
  bool override_value(const json& v, const std::string& where) {
    if (v.is_number() || v.is_boolean() || v.is_string()) return true;
    if (v.is_array() && !v.empty() &&
        std::all_of(v.begin(), v.end(), [](const json& x) { return is_integer(x); }))
      return true;
    add(where + ": expected a number, true/false, a string or a list of integers, got " + v.dump());
    return false;
  }

  bool override_key(const std::string& key, const std::string& where) {
    if (const auto r = kReserved.find(key); r != kReserved.end()) {
      add(where + ": '" + key + "' is not an override here (" + r->second + ")");
      return false;
    }
    static const json fields = agent::to_json(agent::Config{});
    if (!fields.contains(key)) {
      std::vector<std::string> known;
      for (const auto& [k, x] : fields.items())
        if (!kReserved.count(k)) known.push_back(k);
      add(where + ": unknown ngdqn config field '" + key + "' (known: " + join(known) + ")");
      return false;
    }
    return true;
  }

  void grid(const json& v, const std::string& where, SpecPart& part) {
    if (!v.is_object()) {
      add(where + ": expected an object of field -> list of values, got " + v.dump());
      return;
    }
    for (const auto& [key, values] : v.items()) {
      const std::string at = where + "." + key;
      if (!override_key(key, at)) continue;
      if (!values.is_array() || values.empty()) {
        add(at + ": expected a non-empty list of values, got " + values.dump());
        continue;
      }
      std::vector<json> list;
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::string item = at + "[" + std::to_string(i) + "]";
        if (!override_value(values[i], item)) continue;
        if (std::find(list.begin(), list.end(), values[i]) != list.end()) {
          add(item + ": " + values[i].dump() + " is listed twice");
          continue;
        }
        list.push_back(values[i]);
      }
      part.set.erase(key);
      part.grid[key] = std::move(list);
    }
  }

  void set(const json& v, const std::string& where, SpecPart& part) {
    if (!v.is_object()) {
      add(where + ": expected an object of field -> value, got " + v.dump());
      return;
    }
    for (const auto& [key, value] : v.items()) {
      const std::string at = where + "." + key;
      if (!override_key(key, at) || !override_value(value, at)) continue;
      part.grid.erase(key);
      part.set[key] = value;
    }
  }

  void unknown_keys(const json& j, const std::vector<std::string>& known, const std::string& where,
                    const std::string& hint = "") {
    for (const auto& [key, v] : j.items()) {
      if (!contains(known, key))
        add(where + "unknown key '" + key + "' (known: " + join(known) + ")" + hint);
    }
  }

  // The keys a part and the top level share, applied onto `part` (a part starts as a copy of the
  // top level's: its own keys replace them; its grid and set keys replace the same keys).
  void part_fields(const json& j, const std::string& prefix, SpecPart& part) {
    if (j.contains("envs"))
      part.envs = names(j["envs"], prefix + "envs", agent::preset_envs(), "environment");
    if (j.contains("presets"))
      part.presets = names(j["presets"], prefix + "presets", agent::preset_names(), "preset");
    if (j.contains("seeds")) part.seeds = seeds(j["seeds"], prefix + "seeds");
    if (j.contains("episodes"))
      per_env_integer(j["episodes"], prefix + "episodes", part.episodes, part.episodes_by_env);
    if (j.contains("time_budget"))
      per_env_integer(j["time_budget"], prefix + "time_budget", part.time_budget,
                      part.time_budget_by_env);
    // A key in both grid and set of the same block is ambiguous.
    if (j.contains("grid") && j.contains("set") && j["grid"].is_object() && j["set"].is_object()) {
      for (const auto& [key, v] : j["set"].items())
        if (j["grid"].contains(key)) add(prefix + "set." + key + ": also in " + prefix + "grid");
    }
    if (j.contains("grid")) grid(j["grid"], prefix + "grid", part);
    if (j.contains("set")) set(j["set"], prefix + "set", part);
  }
};

}  // namespace

SpecError::SpecError(std::vector<std::string> problems)
    : std::runtime_error(joined_problems(problems)), problems_(std::move(problems)) {}

const std::vector<std::string>& spec_keys() {
  static const std::vector<std::string> keys = {"name",
                                                "description",
                                                "envs",
                                                "presets",
                                                "seeds",
                                                "episodes",
                                                "time_budget",
                                                "grid",
                                                "set",
                                                "parts",
                                                "checkpoint_every",
                                                "log_fisher",
                                                "log_every",
                                                "log_episodes",
                                                "paper_reference"};
  return keys;
}

const std::vector<std::string>& part_keys() {
  static const std::vector<std::string> keys = {"description", "envs",        "presets", "seeds",
                                                "episodes",    "time_budget", "grid",    "set"};
  return keys;
}

Spec parse_spec(const json& j, const std::string& default_name) {
  Checker check;
  Spec spec;
  spec.source = j;
  spec.name = default_name;
  if (!j.is_object()) throw SpecError({"a spec must be a JSON object, got " + j.dump()});
  check.unknown_keys(j, spec_keys(), "");

  if (j.contains("name")) {
    if (!j["name"].is_string() || j["name"].get<std::string>().empty())
      check.add("name: expected a non-empty string, got " + j["name"].dump());
    else
      spec.name = j["name"].get<std::string>();
  }
  if (j.contains("description")) {
    if (!j["description"].is_string())
      check.add("description: expected a string, got " + j["description"].dump());
    else
      spec.description = j["description"].get<std::string>();
  }
  if (j.contains("checkpoint_every")) {
    if (const auto x = check.integer(j["checkpoint_every"], "checkpoint_every", 0))
      spec.checkpoint_every = static_cast<int>(*x);
  }
  if (j.contains("log_fisher")) {
    if (!j["log_fisher"].is_boolean())
      check.add("log_fisher: expected true or false, got " + j["log_fisher"].dump());
    else
      spec.log_fisher = j["log_fisher"].get<bool>();
  }
  if (j.contains("paper_reference")) {
    if (!j["paper_reference"].is_boolean())
      check.add("paper_reference: expected true or false, got " + j["paper_reference"].dump());
    else
      spec.paper_reference = j["paper_reference"].get<bool>();
  }
  for (const char* key : {"log_every", "log_episodes"}) {
    if (!j.contains(key)) continue;
    if (!spec.log_fisher) check.add(std::string(key) + ": needs \"log_fisher\": true");
    if (const auto x = check.integer(j[key], key, 1)) {
      if (std::string(key) == "log_every")
        spec.log_every = static_cast<int>(*x);
      else
        spec.log_episodes = static_cast<int>(*x);
    }
  }

  SpecPart top;
  check.part_fields(j, "", top);
  std::set<std::string> spec_envs(top.envs.begin(), top.envs.end());
  if (!j.contains("parts")) {
    spec.parts.push_back(top);
  } else if (!j["parts"].is_array() || j["parts"].empty()) {
    check.add("parts: expected a non-empty list of objects, got " + j["parts"].dump());
  } else {
    for (std::size_t i = 0; i < j["parts"].size(); ++i) {
      const json& p = j["parts"][i];
      const std::string prefix = "parts[" + std::to_string(i) + "].";
      if (!p.is_object()) {
        check.add("parts[" + std::to_string(i) + "]: expected an object, got " + p.dump());
        continue;
      }
      check.unknown_keys(p, part_keys(), prefix,
                         " (checkpoint and Fisher logging options belong to the top level)");
      SpecPart part = top;
      check.part_fields(p, prefix, part);
      if (p.contains("description") && !p["description"].is_string())
        check.add(prefix + "description: expected a string, got " + p["description"].dump());
      spec.parts.push_back(std::move(part));
      if (p.contains("envs"))
        for (const auto& e : spec.parts.back().envs) spec_envs.insert(e);
    }
  }

  for (std::size_t i = 0; i < spec.parts.size(); ++i) {
    const std::string where =
        j.contains("parts") ? "parts[" + std::to_string(i) + "]" : std::string("the spec");
    const auto& part = spec.parts[i];
    const char* missing[] = {part.envs.empty() ? "envs" : nullptr,
                             part.presets.empty() ? "presets" : nullptr,
                             part.seeds.empty() ? "seeds" : nullptr};
    for (const char* m : missing) {
      // Report a missing key once, not once more for a key that was present but bad.
      if (m != nullptr && !j.contains(m) &&
          !(j.contains("parts") && j["parts"][i].is_object() && j["parts"][i].contains(m)))
        check.add(where + ": no \"" + std::string(m) + "\"");
    }
  }
  // Per-environment episodes and budgets must name environments the spec runs.
  std::set<std::string> reported;
  for (const auto& part : spec.parts)
    for (const auto& [key, by_env] : {std::pair{"episodes", &part.episodes_by_env},
                                      std::pair{"time_budget", &part.time_budget_by_env}})
      for (const auto& [env, n] : *by_env) {
        const std::string where = std::string(key) + "." + env;
        if (!spec_envs.count(env) && reported.insert(where).second)
          check.add(where + ": '" + env + "' is not one of the spec's envs");
      }

  if (!check.problems.empty()) throw SpecError(check.problems);
  return spec;
}

Spec read_spec(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw SpecError({file.string() + ": cannot be read"});
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw SpecError({file.string() + ": not valid JSON: " + e.what()});
  }
  try {
    return parse_spec(j, file.stem().string());
  } catch (const SpecError& e) {
    std::vector<std::string> problems;
    for (const auto& p : e.problems()) problems.push_back(file.string() + ": " + p);
    throw SpecError(problems);
  }
}

}  // namespace fisherkit::sweep
