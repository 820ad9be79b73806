#include <string>

#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/output.hpp"
#include "json_helpers.hpp"

namespace fisherkit::analysis {
namespace {

using Json = nlohmann::ordered_json;
using detail::number_of;

std::string cell(const Json& stats, double scale = 1.0) {
  if (!stats.is_object()) return "–";
  return format_short(number_of(stats["median"]) * scale) + " [" +
         format_short(number_of(stats["q1"]) * scale) + ", " +
         format_short(number_of(stats["q3"]) * scale) + "]";
}

std::string percent(const Json& value) {
  const double v = number_of(value);
  return std::isfinite(v) ? format_short(100.0 * v) + " %" : "–";
}

void flatten(const Json& j, const std::string& prefix, std::string& out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      // The plan and the settings table get their own sections below the methods' table.
      if (prefix.empty() && (key == "method_schedule" || key == "cross_check" || key == "settings"))
        continue;
      flatten(value, prefix.empty() ? key : prefix + "." + key, out);
    }
    return;
  }
  out += "- `" + prefix + "`: " + (j.is_string() ? j.get<std::string>() : j.dump()) + "\n";
}

std::string number_text(const Json& v) {
  return v.is_number() ? format_short(v.get<double>()) : "–";
}

// One row per (setting, method): the compared settings side by side.
std::string settings_section(const Json& summary) {
  std::string md =
      "\n### Per setting\n\n" + std::to_string(summary["settings"].size()) +
      " settings, every combination of the lists, compared on the same systems; the table above "
      "is the first (s0). Methods that do not read rtol and maxit (exact, K-FAC) ran once per "
      "damping, under its first setting. Each cell: median [Q1, Q3] over the updates.\n\n";
  md += "| Setting | rtol | maxit | d | d / λmax |\n|---|---|---|---|---|\n";
  for (const auto& t : summary["settings"]) {
    md += "| " + t["setting"].get<std::string>() + " | " + number_text(t["rtol"]) + " | " +
          number_text(t["maxit"]) + " | " + number_text(t["damping"]) + " | " +
          cell(t["damping_over_lambda_max"]) + " |\n";
  }
  md +=
      "\n| Setting | Method | angle to exact (rad) | step / exact step | iterations | operator "
      "applications | time per solve (ms) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [label, per] : summary["by_setting"].items()) {
    for (const auto& [method, m] : per.items()) {
      md += "| " + label + " | " + method + " | " + cell(m["angle_to_exact"]) + " | " +
            cell(m["step_norm_ratio_to_exact"]) + " | " + cell(m["iterations"]) + " | " +
            cell(m["operator_applications"]) + " | " + cell(m["seconds"], 1e3) + " |\n";
    }
  }
  if (summary.contains("by_damping")) {
    md += "\n| d | exact step norm ‖x*‖ | d / λmax |\n|---|---|---|\n";
    for (const auto& b : summary["by_damping"]) {
      md += "| " + number_text(b["damping"]) + " | " + cell(b["exact_step_norm"]) + " | " +
            cell(b["damping_over_lambda_max"]) + " |\n";
    }
  }
  return md;
}

// The paper's band in the unit the row is read in: times in ms, shares in %.
std::string scaled_band(const Json& band, double scale) {
  return format_short(number_of(band[0]) * scale) + "–" + format_short(number_of(band[1]) * scale);
}

std::string paper_figure3_markdown(const Json& p) {
  const std::string window = std::to_string(p["window"].get<std::size_t>());
  std::string md = "\n### Against the paper's Figure 3\n\n";
  md += "Paper: " + p["source"].get<std::string>() + ". Ours: median [Q1, Q3] over the updates, " +
        "and the range of the " + window + "-update moving average (what the paper plots), with " +
        "the share of it inside the paper's band. Times in ms.\n\n";
  md += "| Quantity | paper | ours: median [Q1, Q3] | ours: moving average min–max | in band |\n";
  md += "|---|---|---|---|---|\n";
  for (const Json& r : p["rows"]) {
    const std::string q = r["quantity"].get<std::string>();
    const double scale = q.rfind("seconds.", 0) == 0 ? 1e3 : 1.0;
    const Json& ma = r["ours_moving_average"];
    md += "| " + r["label"].get<std::string>() + " | " + scaled_band(r["paper"], scale) + " | " +
          cell(r["ours"], scale) + " | " + format_short(number_of(ma["min"]) * scale) + "–" +
          format_short(number_of(ma["max"]) * scale) + " | " +
          percent(r["moving_average_fraction_in_paper_band"]) + " |\n";
  }
  md += "\nIssue 12's checks (values against their targets):\n\n";
  md += "| Check | value | target | within |\n|---|---|---|---|\n";
  for (const Json& c : p["checks"]) {
    const Json& w = c["within"];
    md += "| " + c["check"].get<std::string>() + " | " + format_short(number_of(c["value"])) +
          " | [" + format_short(number_of(c["target"][0])) + ", " +
          format_short(number_of(c["target"][1])) + "] | " +
          (w.is_boolean() ? (w.get<bool>() ? "yes" : "no") : "–") + " |\n";
  }
  return md;
}

}  // namespace

std::string inversion_markdown(const Json& summary) {
  std::string md = "## Inversion study\n\n";
  if (summary.contains("run") && summary["run"].is_object() && !summary["run"].empty()) {
    md += "Settings (run.json):\n\n";
    flatten(summary["run"], "", md);
    md += "\n";
  }
  const auto& source = summary["source"];
  md += std::to_string(source["updates"].get<std::size_t>()) + " updates, " +
        std::to_string(source["per_update_rows"].get<std::size_t>()) +
        " solves. Each cell: median [Q1, Q3] over the updates.";
  if (summary.contains("reference_step") && summary["reference_step"].is_string()) {
    md += " Exact step: " + summary["reference_step"].get<std::string>() + ".";
  }
  md += "\n\n";
  md +=
      "| Method | step norm | step / exact step | angle to exact (rad) | relative residual | "
      "iterations | operator applications | time per solve (ms) | time / Gauss-Jordan |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [method, m] : summary["methods"].items()) {
    const double ratio = number_of(m["median_seconds_ratio_to_gauss_jordan"]);
    std::string ratio_text = "–";
    if (std::isfinite(ratio)) {
      ratio_text = format_short(ratio);
      const double speedup = number_of(m["speedup_over_gauss_jordan"]);
      if (std::isfinite(speedup) && speedup >= 1.0 && method != "gauss-jordan") {
        ratio_text += " (" + format_short(speedup) + "× faster)";
      } else if (std::isfinite(speedup) && speedup < 1.0) {
        ratio_text += " (" + format_short(1.0 / speedup) + "× slower)";
      }
    }
    md += "| " + method + " | " + cell(m["step_norm"]) + " | " +
          cell(m["step_norm_ratio_to_exact"]) + " | " + cell(m["angle_to_exact"]) + " | " +
          cell(m["relative_residual"]) + " | " + cell(m["iterations"]) + " | " +
          cell(m["operator_applications"]) + " | " + cell(m["seconds"], 1e3) + " | " + ratio_text +
          " |\n";
  }
  if (summary.contains("method_schedule") && summary["method_schedule"].is_object()) {
    std::string thinned;
    for (const auto& [method, plan] : summary["method_schedule"].items()) {
      if (!plan.is_object() || plan.value("every", 1) == 1) continue;
      thinned += "- `" + method + "`: " + plan.value("schedule", std::string("?")) + " — " +
                 plan.value("reason", std::string("no reason given")) + "\n";
    }
    const Json cc = summary.value("cross_check", Json::object());
    if (cc.is_object() && cc.value("every", 1) > 1) {
      thinned +=
          "- the p × p cross-check of the exact step: " + cc.value("schedule", std::string("?")) +
          " — " + cc.value("reason", std::string("no reason given")) + "\n";
    }
    if (!thinned.empty()) md += "\nNot run at every compared update:\n\n" + thinned;
  }
  if (summary.contains("reference_cross_check")) {
    const auto& cc = summary["reference_cross_check"];
    const std::size_t checked = cc["updates_checked"].get<std::size_t>();
    if (checked > 0) {
      md += "\nCross-check of the exact step against the p × p eigendecomposition of F on " +
            std::to_string(checked) + " updates: relative step difference median " +
            format_short(number_of(cc["step_difference"]["median"])) + ", max " +
            format_short(number_of(cc["step_difference"]["max"])) +
            "; λmax relative difference median " +
            format_short(number_of(cc["lambda_max_relative_difference"]["median"])) + ", max " +
            format_short(number_of(cc["lambda_max_relative_difference"]["max"])) + ".\n";
    }
  }
  if (summary.contains("cross_check") && summary["cross_check"].is_object() &&
      !summary["cross_check"].value("enabled", true)) {
    md += "\nNo p × p cross-check of the exact step: " +
          summary["cross_check"].value("reason", std::string("no reason given")) + ".\n";
  }
  md += "\n| Quantity | median [Q1, Q3] | min | max |\n|---|---|---|---|\n";
  const auto quantity = [&](const char* name, const Json& s) {
    md += std::string("| ") + name + " | " + cell(s) + " | " + format_short(number_of(s["min"])) +
          " | " + format_short(number_of(s["max"])) + " |\n";
  };
  quantity("damping", summary["damping"]);
  quantity("λmax (exact)", summary["lambda_max_exact"]);
  quantity("damping / λmax", summary["damping_over_lambda_max"]);
  md += "\nDamping / λmax lies in [5 %, 10 %] on " +
        percent(summary["damping_over_lambda_max"]["fraction_in_5_to_10_percent"]) +
        " of the updates.\n\n";
  md +=
      "| λmax estimator | relative error: median | max | within 1e-2 | within 1e-6 | "
      "operator applications |\n|---|---|---|---|---|---|\n";
  for (const auto& [name, e] : summary["lambda_max_estimators"].items()) {
    md += "| " + name + " | " + format_short(number_of(e["relative_error"]["median"])) + " | " +
          format_short(number_of(e["relative_error"]["max"])) + " | " +
          percent(e["fraction_within_1e-2"]) + " | " + percent(e["fraction_within_1e-6"]) + " | " +
          cell(e["operator_applications"]) + " |\n";
  }
  if (summary.contains("settings")) md += settings_section(summary);
  md += "\nQuantiles: " + summary["quantile_definition"].get<std::string>() +
        ". Time ratio: the method's median time over Gauss-Jordan's median time in the same "
        "run. Relative error: |estimate − exact| / exact.\n";
  if (summary.contains("paper_figure3")) md += paper_figure3_markdown(summary["paper_figure3"]);
  return md;
}

}  // namespace fisherkit::analysis
