#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "fisherkit/analysis/output.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "json_helpers.hpp"

namespace fisherkit::analysis {
namespace {

using Json = nlohmann::ordered_json;
using detail::number_or_null;
using detail::to_json;

std::string seed_text(const Json& seed) {
  return seed.is_string() ? seed.get<std::string>() : seed.dump();
}

std::size_t preset_rank(const std::string& preset) {
  const auto it = std::find(kPresetOrder.begin(), kPresetOrder.end(), preset);
  return static_cast<std::size_t>(it - kPresetOrder.begin());
}

std::string optional_number(const std::optional<double>& v) {
  return v ? format_double(*v) : std::string();
}

// A config value as a settings word: strings as they are, numbers shortest, lists as 64x64; never
// a comma, a quote or a blank, so runs.csv and groups.csv stay plain CSV.
std::string setting_text(const Json& v) {
  std::string s;
  if (v.is_string()) {
    s = v.get<std::string>();
  } else if (v.is_number_float()) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v.get<double>());
    s.assign(buf, r.ptr);
  } else if (v.is_array()) {
    for (const auto& x : v) s += (s.empty() ? "" : "x") + setting_text(x);
  } else {
    s = v.dump();
  }
  for (char& c : s)
    if (c == ',' || c == '"' || c == ' ' || c == '\n' || c == '\r') c = '_';
  return s;
}

// Per run, the fields (other than seed) that differ between the runs of its (env, preset).
std::vector<std::string> settings_of(const std::vector<RunData>& runs) {
  std::map<std::pair<std::string, std::string>, std::vector<std::size_t>> by_pair;
  for (std::size_t i = 0; i < runs.size(); ++i) by_pair[{runs[i].env, runs[i].preset}].push_back(i);
  std::vector<std::string> out(runs.size());
  for (const auto& [pair, members] : by_pair) {
    std::set<std::string> keys;
    for (const auto i : members)
      if (runs[i].config.is_object())
        for (const auto& [k, v] : runs[i].config.items()) keys.insert(k);
    keys.erase("seed");
    const auto value = [&](std::size_t i, const std::string& k) {
      return runs[i].config.is_object() && runs[i].config.contains(k) ? runs[i].config[k] : Json();
    };
    for (const auto& k : keys) {
      bool varies = false;
      for (const auto i : members) varies = varies || value(i, k) != value(members.front(), k);
      if (!varies) continue;
      for (const auto i : members)
        out[i] += (out[i].empty() ? "" : " ") + k + "=" + setting_text(value(i, k));
    }
  }
  return out;
}

}  // namespace

RunsAnalysis analyze_runs(const std::vector<RunData>& runs, std::size_t window) {
  RunsAnalysis analysis;
  const auto settings = settings_of(runs);
  for (const auto& run : runs) {
    RunResult r;
    r.settings = settings[analysis.runs.size()];
    r.label = run.label();
    r.env = run.env;
    r.preset = run.preset;
    r.seed = run.seed;
    r.episodes = run.returns.size();
    for (double s : run.steps) r.total_steps += s;
    r.best_average = best_window_average(run.returns, window);
    bool same_episodes = true;
    if (run.summary.is_object()) {
      const auto& js = run.summary;
      if (js.contains("best_100_episode_average") && js["best_100_episode_average"].is_number()) {
        r.reported_best_average = js["best_100_episode_average"].get<double>();
      }
      if (js.contains("wall_seconds") && js["wall_seconds"].is_number()) {
        r.wall_seconds = js["wall_seconds"].get<double>();
      }
      if (js.contains("episodes") && js["episodes"].is_number()) {
        same_episodes = js["episodes"].get<double>() == static_cast<double>(r.episodes);
      }
    }
    for (auto it = run.wall_seconds.rbegin(); it != run.wall_seconds.rend(); ++it) {
      if (std::isfinite(*it)) {
        r.wall_seconds = *it;
        break;
      }
    }
    if (r.best_average && r.reported_best_average && same_episodes) {
      r.reported_compared = true;
      const double scale = std::max(1.0, std::fabs(*r.best_average));
      r.reported_agrees = std::fabs(*r.best_average - *r.reported_best_average) <= 1e-9 * scale;
    }
    r.mean_solve_seconds = describe(run.solve_seconds).mean;
    analysis.runs.push_back(std::move(r));
  }
  std::vector<std::tuple<std::string, std::string, std::string>> keys;
  for (const auto& r : analysis.runs) {
    const auto key = std::make_tuple(r.env, r.preset, r.settings);
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
    const auto ra = preset_rank(std::get<1>(a));
    const auto rb = preset_rank(std::get<1>(b));
    if (ra != rb) return ra < rb;
    if (std::get<1>(a) != std::get<1>(b)) return std::get<1>(a) < std::get<1>(b);
    return std::get<2>(a) < std::get<2>(b);
  });
  for (const auto& [env, preset, setting] : keys) {
    GroupResult g;
    g.env = env;
    g.preset = preset;
    g.settings = setting;
    std::vector<double> scores;
    for (const auto& r : analysis.runs) {
      if (r.env != env || r.preset != preset || r.settings != setting) continue;
      ++g.runs;
      if (r.best_average) scores.push_back(*r.best_average);
    }
    g.scored_runs = scores.size();
    g.best_average = describe(scores);
    analysis.groups.push_back(std::move(g));
  }
  return analysis;
}

std::optional<PaperScore> paper_score_for(const GroupResult& group, std::size_t window) {
  if (window != 100 || !group.settings.empty()) return std::nullopt;
  return paper_figure2_score(group.env, group.preset);
}

Json runs_summary_json(const RunsAnalysis& analysis, std::size_t window, bool paper_reference) {
  Json j;
  j["score"] = "best " + std::to_string(window) +
               "-episode average: the largest mean return over every complete window of " +
               std::to_string(window) + " consecutive episodes, the last window included (Gym)";
  j["window"] = window;
  j["quantile_definition"] = kQuantileDefinition;
  Json groups = Json::array();
  for (const auto& g : analysis.groups) {
    Json e;
    e["env"] = g.env;
    e["preset"] = g.preset;
    e["runs"] = g.runs;
    e["scored_runs"] = g.scored_runs;
    e["best_average"] = to_json(g.best_average);
    e["settings"] = g.settings;
    if (paper_reference) {
      if (const auto p = paper_score_for(g, window)) {
        e["paper"] = {{"median", p->median},
                      {"low", p->low},
                      {"high", p->high},
                      {"spread", p->spread},
                      {"approximate", p->approximate}};
      } else {
        e["paper"] = nullptr;
      }
    }
    groups.push_back(std::move(e));
  }
  j["groups"] = std::move(groups);
  Json runs = Json::array();
  for (const auto& r : analysis.runs) {
    Json e;
    e["label"] = r.label;
    e["env"] = r.env;
    e["preset"] = r.preset;
    e["seed"] = r.seed;
    e["episodes"] = r.episodes;
    e["total_steps"] = r.total_steps;
    e["best_average"] = r.best_average ? Json(*r.best_average) : Json(nullptr);
    e["reported_best_average"] =
        r.reported_best_average ? Json(*r.reported_best_average) : Json(nullptr);
    e["reported_compared"] = r.reported_compared;
    e["reported_agrees"] = r.reported_agrees;
    e["mean_solve_seconds"] = number_or_null(r.mean_solve_seconds);
    e["wall_seconds"] = r.wall_seconds ? Json(*r.wall_seconds) : Json(nullptr);
    e["settings"] = r.settings;
    runs.push_back(std::move(e));
  }
  j["runs"] = std::move(runs);
  return j;
}

std::string runs_csv(const RunsAnalysis& analysis) {
  std::string out =
      "label,env,preset,seed,episodes,total_steps,best_average,reported_best_average,"
      "reported_compared,reported_agrees,mean_solve_seconds,wall_seconds,settings\n";
  for (const auto& r : analysis.runs) {
    out += r.label + "," + r.env + "," + r.preset + "," + seed_text(r.seed) + "," +
           std::to_string(r.episodes) + "," + format_double(r.total_steps) + "," +
           optional_number(r.best_average) + "," + optional_number(r.reported_best_average) + "," +
           (r.reported_compared ? "true" : "false") + "," + (r.reported_agrees ? "true" : "false") +
           "," + (std::isfinite(r.mean_solve_seconds) ? format_double(r.mean_solve_seconds) : "") +
           "," + optional_number(r.wall_seconds) + "," + r.settings + "\n";
  }
  return out;
}

std::string groups_csv(const RunsAnalysis& analysis) {
  std::string out = "env,preset,runs,scored_runs,mean,median,q1,q3,iqr,min,max,settings\n";
  for (const auto& g : analysis.groups) {
    const auto& s = g.best_average;
    const auto v = [](double x) { return std::isfinite(x) ? format_double(x) : std::string(); };
    out += g.env + "," + g.preset + "," + std::to_string(g.runs) + "," +
           std::to_string(g.scored_runs) + "," + v(s.mean) + "," + v(s.median) + "," + v(s.q1) +
           "," + v(s.q3) + "," + v(s.iqr()) + "," + v(s.min) + "," + v(s.max) + "," + g.settings +
           "\n";
  }
  return out;
}

std::string runs_markdown(const RunsAnalysis& analysis, std::size_t window, bool paper_reference) {
  const std::string w = std::to_string(window);
  // A Settings column only when some group has settings (runs that differ by more than seeds).
  const bool with_settings = std::any_of(analysis.groups.begin(), analysis.groups.end(),
                                         [](const GroupResult& g) { return !g.settings.empty(); });
  std::string md = "## Best " + w + "-episode averages\n\n";
  md += std::string("| Env | Preset | ") + (with_settings ? "Settings | " : "") +
        "runs | mean | median | IQR [Q1, Q3] | min | max |" +
        (paper_reference ? " paper (ngdqn.md §7) |" : "") + "\n";
  md += std::string("|---|---|") + (with_settings ? "---|" : "") + "---|---|---|---|---|---|" +
        (paper_reference ? "---|" : "") + "\n";
  for (const auto& g : analysis.groups) {
    const auto& s = g.best_average;
    std::string runs = std::to_string(g.scored_runs);
    if (g.scored_runs != g.runs) runs += " of " + std::to_string(g.runs);
    md += "| " + g.env + " | " + g.preset + " | " +
          (with_settings ? (g.settings.empty() ? "–" : g.settings) + " | " : "") + runs + " | " +
          format_short(s.mean) + " | " + format_short(s.median) + " | " + format_short(s.iqr()) +
          " [" + format_short(s.q1) + ", " + format_short(s.q3) + "] | " + format_short(s.min) +
          " | " + format_short(s.max) + " |";
    if (paper_reference) {
      const auto p = paper_score_for(g, window);
      md += " " + (p ? paper_score_text(*p) + ", " + std::string(p->spread) : std::string("–")) +
            " |";
    }
    md += "\n";
  }
  md += "\n| Run | Env | Preset | seed | episodes | steps | best " + w +
        " | summary.json | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : analysis.runs) {
    std::string reported = "–";
    if (r.reported_best_average && !r.reported_compared) {
      reported = "not compared (other episode count)";
    } else if (r.reported_best_average) {
      reported = r.reported_agrees ? "agrees"
                                   : "**differs: " + format_short(*r.reported_best_average) + "**";
    }
    md += "| " + r.label + " | " + r.env + " | " + r.preset + " | " + seed_text(r.seed) + " | " +
          std::to_string(r.episodes) + " | " + format_short(r.total_steps) + " | " +
          (r.best_average ? format_short(*r.best_average) : "– (fewer than " + w + " episodes)") +
          " | " + reported + " | " + (r.wall_seconds ? format_short(*r.wall_seconds) : "–") +
          " |\n";
  }
  md += "\nScore: the largest mean return over every complete window of " + w +
        " consecutive episodes, the last window included (Gym's rule), recomputed from "
        "episodes.csv. Quantiles: " +
        std::string(kQuantileDefinition) + ".\n";
  if (paper_reference)
    md +=
        "\nPaper: the best 100-episode averages of the paper's Figure 2 (10 runs per method) as "
        "../shared/reference/ngdqn.md §7 gives them, median (spread); ≈ where read off the "
        "published plot. Only for the paper's own (env, preset) pairs, nothing else varied.\n";
  return md;
}

}  // namespace fisherkit::analysis
