#include <algorithm>
#include <cmath>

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

}  // namespace

RunsAnalysis analyze_runs(const std::vector<RunData>& runs, std::size_t window) {
  RunsAnalysis analysis;
  for (const auto& run : runs) {
    RunResult r;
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
  std::vector<std::pair<std::string, std::string>> keys;
  for (const auto& r : analysis.runs) {
    if (std::find(keys.begin(), keys.end(), std::make_pair(r.env, r.preset)) == keys.end()) {
      keys.emplace_back(r.env, r.preset);
    }
  }
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    const auto ra = preset_rank(a.second);
    const auto rb = preset_rank(b.second);
    return ra != rb ? ra < rb : a.second < b.second;
  });
  for (const auto& [env, preset] : keys) {
    GroupResult g;
    g.env = env;
    g.preset = preset;
    std::vector<double> scores;
    for (const auto& r : analysis.runs) {
      if (r.env != env || r.preset != preset) continue;
      ++g.runs;
      if (r.best_average) scores.push_back(*r.best_average);
    }
    g.scored_runs = scores.size();
    g.best_average = describe(scores);
    analysis.groups.push_back(std::move(g));
  }
  return analysis;
}

Json runs_summary_json(const RunsAnalysis& analysis, std::size_t window) {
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
    runs.push_back(std::move(e));
  }
  j["runs"] = std::move(runs);
  return j;
}

std::string runs_csv(const RunsAnalysis& analysis) {
  std::string out =
      "label,env,preset,seed,episodes,total_steps,best_average,reported_best_average,"
      "reported_compared,reported_agrees,mean_solve_seconds,wall_seconds\n";
  for (const auto& r : analysis.runs) {
    out += r.label + "," + r.env + "," + r.preset + "," + seed_text(r.seed) + "," +
           std::to_string(r.episodes) + "," + format_double(r.total_steps) + "," +
           optional_number(r.best_average) + "," + optional_number(r.reported_best_average) + "," +
           (r.reported_compared ? "true" : "false") + "," + (r.reported_agrees ? "true" : "false") +
           "," + (std::isfinite(r.mean_solve_seconds) ? format_double(r.mean_solve_seconds) : "") +
           "," + optional_number(r.wall_seconds) + "\n";
  }
  return out;
}

std::string groups_csv(const RunsAnalysis& analysis) {
  std::string out = "env,preset,runs,scored_runs,mean,median,q1,q3,iqr,min,max\n";
  for (const auto& g : analysis.groups) {
    const auto& s = g.best_average;
    const auto v = [](double x) { return std::isfinite(x) ? format_double(x) : std::string(); };
    out += g.env + "," + g.preset + "," + std::to_string(g.runs) + "," +
           std::to_string(g.scored_runs) + "," + v(s.mean) + "," + v(s.median) + "," + v(s.q1) +
           "," + v(s.q3) + "," + v(s.iqr()) + "," + v(s.min) + "," + v(s.max) + "\n";
  }
  return out;
}

std::string runs_markdown(const RunsAnalysis& analysis, std::size_t window) {
  const std::string w = std::to_string(window);
  std::string md = "## Best " + w + "-episode averages\n\n";
  md += "| Env | Preset | runs | mean | median | IQR [Q1, Q3] | min | max |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : analysis.groups) {
    const auto& s = g.best_average;
    std::string runs = std::to_string(g.scored_runs);
    if (g.scored_runs != g.runs) runs += " of " + std::to_string(g.runs);
    md += "| " + g.env + " | " + g.preset + " | " + runs + " | " + format_short(s.mean) + " | " +
          format_short(s.median) + " | " + format_short(s.iqr()) + " [" + format_short(s.q1) +
          ", " + format_short(s.q3) + "] | " + format_short(s.min) + " | " + format_short(s.max) +
          " |\n";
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
  return md;
}

}  // namespace fisherkit::analysis
