#include "fisherkit/sweep/plan.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace fisherkit::sweep {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::size_t kMaxName = 220;
constexpr std::size_t kKeptPrefix = 190;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string name_value(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '.' || c == '_' || c == '+' || c == '-' || c == '=';
    out += c == ',' ? 'x' : plain ? c : '_';
  }
  return out;
}

// Checks a spec value against the type of the ngdqn config field it overrides; "" if it fits.
std::string type_problem(const json& field, const json& value) {
  if (field.is_boolean() && !value.is_boolean()) return "expected true or false";
  if ((field.is_number_integer() || field.is_number_unsigned()) && !value.is_number_integer() &&
      !value.is_number_unsigned())
    return "expected an integer";
  if (field.is_number_float() && !value.is_number()) return "expected a number";
  if (field.is_string() && !value.is_string()) return "expected a string";
  if (field.is_array() && !value.is_array()) return "expected a list of integers";
  return "";
}

struct Source {
  std::string where;  // "grid.learning_rate" or "parts[1].set.batch_size"
  json value;
};

}  // namespace

std::string override_text(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_float()) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, value.get<double>());
    return std::string(buf, r.ptr);
  }
  if (value.is_array()) {
    std::string s;
    for (const auto& x : value) {
      if (!s.empty()) s += ',';
      s += override_text(x);
    }
    return s;
  }
  return value.dump();  // integers
}

std::string run_name(const std::string& env, const std::string& preset,
                     const std::vector<Override>& overrides, std::uint64_t seed) {
  std::string name = name_value(env) + "__" + name_value(preset);
  for (const auto& o : overrides) name += "__" + name_value(o.key + "=" + o.value);
  const std::string tail = "__seed-" + std::to_string(seed);
  if (name.size() + tail.size() > kMaxName) {
    char hash[32];
    std::snprintf(hash, sizeof hash, "__h%016llx",
                  static_cast<unsigned long long>(fnv1a(name + tail)));
    name = name.substr(0, kKeptPrefix) + hash;
  }
  return name + tail;
}

const PlannedRun* Plan::find(const std::string& name) const {
  for (const auto& r : runs)
    if (r.name == name) return &r;
  return nullptr;
}

Plan make_plan(const Spec& spec) {
  Plan plan;
  plan.spec = spec;
  static const json fields = agent::to_json(agent::Config{});
  const bool several = spec.parts.size() > 1 || spec.source.contains("parts");
  // Problem text -> (runs affected, the first of them).
  std::map<std::string, std::pair<std::size_t, std::string>> problems;
  std::vector<std::string> order;
  const auto problem = [&](const std::string& text, const std::string& run) {
    auto [it, fresh] = problems.try_emplace(text, 0, run);
    if (fresh) order.push_back(text);
    ++it->second.first;
  };
  std::map<std::string, std::size_t> seen;  // name -> part

  for (std::size_t p = 0; p < spec.parts.size(); ++p) {
    const SpecPart& part = spec.parts[p];
    const std::string prefix = several ? "parts[" + std::to_string(p) + "]." : "";
    std::map<std::string, Source> fixed;
    for (const auto& [key, value] : part.set) fixed[key] = {prefix + "set." + key, value};
    // Every combination of the grid, the last key varying fastest.
    std::vector<std::map<std::string, Source>> combos{fixed};
    for (const auto& [key, values] : part.grid) {
      std::vector<std::map<std::string, Source>> next;
      for (const auto& c : combos)
        for (const auto& v : values) {
          auto d = c;
          d[key] = {prefix + "grid." + key, v};
          next.push_back(std::move(d));
        }
      combos = std::move(next);
    }
    for (const auto& env : part.envs)
      for (const auto& preset : part.presets)
        for (const auto& combo : combos)
          for (const auto seed : part.seeds) {
            PlannedRun run;
            run.env = env;
            run.preset = preset;
            run.seed = seed;
            for (const auto& [key, src] : combo)
              run.overrides.push_back({key, override_text(src.value)});
            run.name = run_name(env, preset, run.overrides, seed);
            bool ok = true;
            try {
              agent::Config c = agent::make_preset(preset, env);
              if (part.episodes)
                c.episodes = *part.episodes;
              else if (const auto e = part.episodes_by_env.find(env);
                       e != part.episodes_by_env.end())
                c.episodes = e->second;
              c.seed = seed;
              if (part.time_budget)
                run.time_budget_seconds = *part.time_budget;
              else if (const auto b = part.time_budget_by_env.find(env);
                       b != part.time_budget_by_env.end())
                run.time_budget_seconds = b->second;
              for (const auto& [key, src] : combo) {
                const std::string shown = src.where + " = " + src.value.dump();
                if (const auto t = type_problem(fields.at(key), src.value); !t.empty()) {
                  problem(shown + ": " + t, run.name);
                  ok = false;
                  break;
                }
                try {
                  agent::apply_override(c, key + "=" + override_text(src.value));
                } catch (const std::invalid_argument& e) {
                  problem(shown + ": " + e.what(), run.name);
                  ok = false;
                  break;
                }
              }
              if (ok) {
                agent::validate(c);
                run.episodes = c.episodes;
                run.config = c;
                run.config_json = agent::to_json(c);
              }
            } catch (const std::invalid_argument& e) {
              problem(e.what(), run.name);
              ok = false;
            }
            if (!ok) continue;
            if (const auto [it, fresh] = seen.try_emplace(run.name, p); !fresh) {
              problem("two runs would share the folder " + run.name +
                          (it->second == p ? ""
                                           : " (parts " + std::to_string(it->second) + " and " +
                                                 std::to_string(p) + " overlap)"),
                      run.name);
              continue;
            }
            plan.runs.push_back(std::move(run));
          }
  }
  if (!problems.empty()) {
    std::vector<std::string> list;
    for (const auto& text : order) {
      const auto& [count, first] = problems.at(text);
      list.push_back(text + (count == 1
                                 ? " (run " + first + ")"
                                 : " (" + std::to_string(count) + " runs, e.g. " + first + ")"));
    }
    throw SpecError(list);
  }
  return plan;
}

std::vector<const PlannedRun*> select_runs(const Plan& plan,
                                           const std::optional<std::regex>& match) {
  std::vector<const PlannedRun*> out;
  for (const auto& r : plan.runs)
    if (!match || std::regex_search(r.name, *match)) out.push_back(&r);
  return out;
}

fs::path runs_dir(const fs::path& sweep_dir) {
  return sweep_dir / "runs";
}
fs::path run_dir(const fs::path& sweep_dir, const PlannedRun& run) {
  return runs_dir(sweep_dir) / run.name;
}
fs::path plan_file(const fs::path& sweep_dir) {
  return sweep_dir / "sweep.json";
}
fs::path analysis_dir(const fs::path& sweep_dir) {
  return sweep_dir / "analysis";
}
fs::path slurm_dir(const fs::path& sweep_dir) {
  return sweep_dir / "slurm";
}

std::vector<std::string> fresh_arguments(const Plan& plan, const PlannedRun& run,
                                         const fs::path& folder) {
  std::vector<std::string> a = {"train",
                                "--preset",
                                run.preset,
                                "--env",
                                run.env,
                                "--episodes",
                                std::to_string(run.episodes),
                                "--seed",
                                std::to_string(run.seed)};
  for (const auto& o : run.overrides) {
    a.push_back("--set");
    a.push_back(o.key + "=" + o.value);
  }
  a.push_back("--checkpoint-every");
  a.push_back(std::to_string(plan.spec.checkpoint_every));
  if (run.time_budget_seconds > 0) {
    a.push_back("--time-budget");
    a.push_back(std::to_string(run.time_budget_seconds));
  }
  if (plan.spec.log_fisher && run.config.algorithm == agent::Algorithm::ngdqn) {
    a.push_back("--log-fisher");
    a.push_back((folder / "fisher.h5").string());
    a.push_back("--log-every");
    a.push_back(std::to_string(plan.spec.log_every));
    if (plan.spec.log_episodes) {
      a.push_back("--log-episodes");
      a.push_back(std::to_string(*plan.spec.log_episodes));
    }
  }
  a.insert(a.end(), {"--progress", "plain", "--force", "--out", folder.string()});
  return a;
}

std::vector<std::string> resume_arguments(const PlannedRun& run, const fs::path& folder) {
  return {"train",
          "--resume",
          folder.string(),
          "--progress",
          "plain",
          "--time-budget",
          std::to_string(run.time_budget_seconds)};
}

json plan_json(const Plan& plan) {
  json runs = json::array();
  for (const auto& r : plan.runs) runs.push_back(r.name);
  return {{"format", 1}, {"name", plan.spec.name}, {"spec", plan.spec.source}, {"runs", runs}};
}

Plan read_plan(const fs::path& sweep_dir) {
  const auto file = plan_file(sweep_dir);
  std::ifstream in(file);
  if (!in) throw SpecError({file.string() + ": no such file (not a sweep folder?)"});
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw SpecError({file.string() + ": not valid JSON: " + e.what()});
  }
  if (!j.is_object() || !j.contains("spec") || !j.contains("name") || !j["name"].is_string())
    throw SpecError({file.string() + ": not a sweep plan (no \"spec\" or \"name\")"});
  try {
    return make_plan(parse_spec(j["spec"], j["name"].get<std::string>()));
  } catch (const SpecError& e) {
    std::vector<std::string> problems;
    for (const auto& p : e.problems()) problems.push_back(file.string() + ": " + p);
    throw SpecError(problems);
  }
}

void write_file_atomically(const fs::path& file, const std::string& text) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("error writing " + tmp.string());
  }
  fs::rename(tmp, file);
}

void write_plan(const Plan& plan, const fs::path& sweep_dir) {
  write_file_atomically(plan_file(sweep_dir), plan_json(plan).dump(2) + "\n");
}

}  // namespace fisherkit::sweep
