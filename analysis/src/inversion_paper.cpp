#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/statistics.hpp"
#include "json_helpers.hpp"

namespace fisherkit::analysis {
namespace {

using detail::number_or_null;
using detail::to_json;
using Json = nlohmann::ordered_json;

// Issue 12 §3's "done when", as targets the values are reported against.
constexpr Band kMedianLambdaMaxTarget{60.0, 100.0};
constexpr double kDampingShareTarget = 0.6;
constexpr Band kMedianAngleTarget{0.03, 0.09};

// A quantity per update, in update order.
using Series = std::vector<std::pair<std::int64_t, double>>;

std::vector<double> values_of(Series series) {
  std::stable_sort(series.begin(), series.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> v;
  v.reserve(series.size());
  for (const auto& p : series) v.push_back(p.second);
  return v;
}

Json band_json(const Band& b) {
  return Json::array({b.low, b.high});
}

Json row(const std::string& quantity, const std::string& label, const Band& paper,
         const Series& series, std::size_t window) {
  const std::vector<double> v = values_of(series);
  Json j;
  j["quantity"] = quantity;
  j["label"] = label;
  j["paper"] = band_json(paper);
  j["ours"] = to_json(describe(v));
  double lo = std::nan(""), hi = std::nan("");
  double inside = std::nan("");
  if (!v.empty()) {
    const std::vector<double> ma = moving_average(v, window);
    const Summary s = describe(ma);
    if (s.count > 0) {
      lo = s.min;
      hi = s.max;
    }
    inside = fraction_within(ma, paper.low, paper.high);
  }
  j["ours_moving_average"] = {{"min", number_or_null(lo)}, {"max", number_or_null(hi)}};
  j["moving_average_fraction_in_paper_band"] = number_or_null(inside);
  return j;
}

Json check(const std::string& name, double value, const Json& target, bool within) {
  Json j;
  j["check"] = name;
  j["value"] = number_or_null(value);
  j["target"] = target;
  j["within"] = std::isfinite(value) ? Json(within) : Json(nullptr);
  return j;
}

}  // namespace

bool is_paper_regime(const InversionData& data) {
  return data.run.is_object() && data.run.contains("regime") && data.run["regime"] == "paper";
}

Json paper_figure3_comparison(const InversionData& data, std::size_t window) {
  const PaperFigure3& paper = kPaperFigure3;
  std::map<std::int64_t, double> exact_norm;
  Series lambda, damping_ratio, exact;
  for (const auto& e : data.eigen) {
    exact_norm[e.update] = e.exact_step_norm;
    lambda.emplace_back(e.update, e.lambda_max_exact);
    damping_ratio.emplace_back(
        e.update, e.lambda_max_exact > 0.0 ? e.damping / e.lambda_max_exact : std::nan(""));
    exact.emplace_back(e.update, e.exact_step_norm);
  }
  struct MethodSeries {
    Series norm, ratio, angle, seconds;
  };
  std::map<std::string, MethodSeries> by_method;
  for (const auto& r : data.per_update) {
    if (r.method != "cg" && r.method != "minres-qlp" && r.method != "gauss-jordan") continue;
    MethodSeries& m = by_method[r.method];
    m.norm.emplace_back(r.update, r.step_norm);
    m.angle.emplace_back(r.update, r.angle_to_exact);
    m.seconds.emplace_back(r.update, r.seconds);
    const auto e = exact_norm.find(r.update);
    m.ratio.emplace_back(r.update, e != exact_norm.end() && e->second > 0.0
                                       ? r.step_norm / e->second
                                       : std::nan(""));
  }
  const auto of = [&](const std::string& method) -> const MethodSeries& {
    return by_method[method];
  };

  Json rows = Json::array();
  rows.push_back(row("lambda_max", "λmax of F", paper.lambda_max, lambda, window));
  rows.push_back(row("damping_over_lambda_max", "d / λmax", paper.damping_over_lambda_max,
                     damping_ratio, window));
  rows.push_back(
      row("angle.cg", "angle to the exact step, CG (rad)", paper.angle, of("cg").angle, window));
  rows.push_back(row("angle.minres-qlp", "angle to the exact step, MINRES-QLP (rad)", paper.angle,
                     of("minres-qlp").angle, window));
  rows.push_back(row("step_norm.cg", "‖x‖, CG", paper.krylov_step_norm, of("cg").norm, window));
  rows.push_back(row("step_norm.minres-qlp", "‖x‖, MINRES-QLP", paper.krylov_step_norm,
                     of("minres-qlp").norm, window));
  rows.push_back(row("step_norm.exact", "‖x*‖, exact step", paper.exact_step_norm, exact, window));
  rows.push_back(
      row("step_norm_ratio.cg", "‖x‖ / ‖x*‖, CG", paper.step_norm_ratio, of("cg").ratio, window));
  rows.push_back(row("step_norm_ratio.minres-qlp", "‖x‖ / ‖x*‖, MINRES-QLP", paper.step_norm_ratio,
                     of("minres-qlp").ratio, window));
  rows.push_back(
      row("seconds.cg", "time per solve, CG", paper.cg_seconds, of("cg").seconds, window));
  rows.push_back(row("seconds.minres-qlp", "time per solve, MINRES-QLP", paper.minres_qlp_seconds,
                     of("minres-qlp").seconds, window));
  rows.push_back(row("seconds.gauss-jordan", "time per solve, Gauss-Jordan (true inverse)",
                     paper.exact_seconds, of("gauss-jordan").seconds, window));

  const double median_lambda = describe(values_of(lambda)).median;
  const double share = fraction_within(values_of(damping_ratio), paper.damping_over_lambda_max.low,
                                       paper.damping_over_lambda_max.high);
  Json checks = Json::array();
  checks.push_back(check(
      "median λmax", median_lambda, band_json(kMedianLambdaMaxTarget),
      median_lambda >= kMedianLambdaMaxTarget.low && median_lambda <= kMedianLambdaMaxTarget.high));
  checks.push_back(check("share of updates with d / λmax in [5 %, 10 %]", share,
                         Json::array({kDampingShareTarget, 1.0}), share >= kDampingShareTarget));
  for (const std::string method : {"cg", "minres-qlp"}) {
    const double median_angle = describe(values_of(of(method).angle)).median;
    checks.push_back(
        check("median " + method + " angle (rad)", median_angle, band_json(kMedianAngleTarget),
              median_angle >= kMedianAngleTarget.low && median_angle <= kMedianAngleTarget.high));
  }

  Json j;
  j["source"] =
      "the paper's Figure 3 as read from the PDF (100-batch moving averages, ngdqn.md §6); the "
      "norm ratio from its 10-15 % shorter Krylov steps; times on the authors' machine";
  j["window"] = window;
  j["rows"] = std::move(rows);
  j["checks"] = std::move(checks);
  return j;
}

}  // namespace fisherkit::analysis
