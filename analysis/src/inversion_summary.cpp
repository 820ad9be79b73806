#include <cmath>
#include <map>

#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/statistics.hpp"
#include "json_helpers.hpp"

namespace fisherkit::analysis {
namespace {

using detail::number_or_null;
using detail::to_json;
using Json = nlohmann::ordered_json;

constexpr double kDampingBandLow = 0.05;
constexpr double kDampingBandHigh = 0.10;

double relative_error(double estimate, double exact) {
  if (!std::isfinite(estimate) || !std::isfinite(exact) || exact == 0.0) return std::nan("");
  return std::fabs(estimate - exact) / std::fabs(exact);
}

Json estimator_json(const std::vector<EigenRow>& eigen, double EigenRow::*estimate,
                    double EigenRow::*applications) {
  std::vector<double> errors;
  std::vector<double> ops;
  for (const auto& row : eigen) {
    errors.push_back(relative_error(row.*estimate, row.lambda_max_exact));
    ops.push_back(row.*applications);
  }
  Json j;
  j["relative_error"] = to_json(describe(errors));
  j["fraction_within_1e-2"] = number_or_null(fraction_within(errors, 0.0, 1e-2));
  j["fraction_within_1e-6"] = number_or_null(fraction_within(errors, 0.0, 1e-6));
  j["operator_applications"] = to_json(describe(ops));
  return j;
}

using Key = std::pair<std::int64_t, double>;  // (update, damping)

// Every metric of one method over the rows of one setting (or, for "methods", of s0).
Json method_json(const InversionData& data, const std::string& method, const std::string& setting,
                 const std::map<Key, const EigenRow*>& eigen_at,
                 const std::map<Key, double>& gauss_jordan_seconds, double gauss_jordan_median) {
  std::vector<double> norm, angle, residual, iterations, ops, seconds, norm_ratio, time_ratio,
      angle_cc;
  for (const auto& row : data.per_update) {
    if (row.method != method || row.setting != setting) continue;
    norm.push_back(row.step_norm);
    angle.push_back(row.angle_to_exact);
    residual.push_back(row.relative_residual);
    iterations.push_back(row.iterations);
    ops.push_back(row.operator_applications);
    seconds.push_back(row.seconds);
    angle_cc.push_back(row.angle_to_cross_check);
    // A row of an old folder whose update eigen.csv lacks has no damping, and no pair.
    if (!std::isfinite(row.damping)) continue;
    const Key key{row.update, row.damping};
    if (const auto e = eigen_at.find(key); e != eigen_at.end()) {
      const double exact = e->second->exact_step_norm;
      norm_ratio.push_back(exact > 0.0 ? row.step_norm / exact : std::nan(""));
    }
    if (const auto g = gauss_jordan_seconds.find(key); g != gauss_jordan_seconds.end()) {
      time_ratio.push_back(g->second > 0.0 ? row.seconds / g->second : std::nan(""));
    }
  }
  Json m;
  m["updates"] = norm.size();
  m["step_norm"] = to_json(describe(norm));
  m["angle_to_exact"] = to_json(describe(angle));
  m["relative_residual"] = to_json(describe(residual));
  m["iterations"] = to_json(describe(iterations));
  m["operator_applications"] = to_json(describe(ops));
  m["seconds"] = to_json(describe(seconds));
  m["step_norm_ratio_to_exact"] = to_json(describe(norm_ratio));
  if (data.has_cross_check) m["angle_to_cross_check"] = to_json(describe(angle_cc));
  const double median_seconds = describe(seconds).median;
  const bool have_gj = std::isfinite(gauss_jordan_median) && gauss_jordan_median > 0.0;
  // The headline ratio compares medians, as "CG's time vs Gauss-Jordan's"; the per-update
  // ratios are kept too since both solves of an update share the same machine state.
  m["median_seconds_ratio_to_gauss_jordan"] =
      number_or_null(have_gj ? median_seconds / gauss_jordan_median : std::nan(""));
  m["speedup_over_gauss_jordan"] = number_or_null(
      have_gj && median_seconds > 0.0 ? gauss_jordan_median / median_seconds : std::nan(""));
  m["per_update_seconds_ratio_to_gauss_jordan"] = to_json(describe(time_ratio));
  return m;
}

std::vector<double> damping_over_lambda_max(const std::vector<const EigenRow*>& rows) {
  std::vector<double> ratio;
  for (const EigenRow* row : rows) {
    ratio.push_back(row->lambda_max_exact > 0.0 ? row->damping / row->lambda_max_exact
                                                : std::nan(""));
  }
  return ratio;
}

}  // namespace

Json inversion_summary(const InversionData& data) {
  Json summary;
  const auto methods = data.methods();
  const auto settings = data.settings();
  const auto dampings = data.dampings();
  const std::string first_setting = settings.empty() ? std::string("s0") : settings.front().label;
  // The eigenvalue summaries are of the first damping's rows: the estimates repeat across the
  // dampings of an update, and the first damping is the one the agent stepped with.
  const double first_damping = dampings.empty() ? std::nan("") : dampings.front();
  std::vector<EigenRow> eigen_first;
  std::map<Key, const EigenRow*> eigen_at;
  std::map<double, std::vector<const EigenRow*>> eigen_by_damping;
  for (const auto& row : data.eigen) {
    eigen_at[{row.update, row.damping}] = &row;
    eigen_by_damping[row.damping].push_back(&row);
    if (row.damping == first_damping) eigen_first.push_back(row);
  }
  std::map<Key, double> gauss_jordan_seconds;
  for (const auto& row : data.per_update) {
    if (row.method == "gauss-jordan" && std::isfinite(row.damping))
      gauss_jordan_seconds[{row.update, row.damping}] = row.seconds;
  }

  summary["source"] = {{"folder", data.folder.string()},
                       {"per_update_rows", data.per_update.size()},
                       {"updates", eigen_first.size()},
                       {"methods", methods}};
  summary["quantile_definition"] = kQuantileDefinition;
  // bench_inversion names its reference in run.json; carry its words rather than guess them.
  summary["reference_step"] =
      data.run.is_object() && data.run.contains("reference_step")
          ? data.run["reference_step"]
          : Json("the exact reference step of bench_inversion (exact_step_norm, angle_to_exact)");
  summary["run"] = data.run;

  // Gauss-Jordan's median time at the first setting (it does not read rtol or maxit).
  double gauss_jordan_median = std::nan("");
  {
    std::vector<double> gj;
    for (const auto& row : data.per_update)
      if (row.method == "gauss-jordan" && row.setting == first_setting) gj.push_back(row.seconds);
    if (!gj.empty()) gauss_jordan_median = describe(gj).median;
  }

  Json per_method = Json::object();
  for (const auto& method : methods) {
    Json m = method_json(data, method, first_setting, eigen_at, gauss_jordan_seconds,
                         gauss_jordan_median);
    if (m["updates"].get<std::size_t>() > 0) per_method[method] = std::move(m);
  }
  summary["methods"] = std::move(per_method);

  if (settings.size() > 1) {
    Json table = Json::array();
    Json by_setting = Json::object();
    for (const SettingInfo& setting : settings) {
      const auto rows = eigen_by_damping.find(setting.damping);
      Json t;
      t["setting"] = setting.label;
      t["rtol"] = number_or_null(setting.rtol);
      t["maxit"] = number_or_null(setting.maxit);
      t["damping"] = number_or_null(setting.damping);
      t["damping_over_lambda_max"] = to_json(describe(damping_over_lambda_max(
          rows != eigen_by_damping.end() ? rows->second : std::vector<const EigenRow*>{})));
      table.push_back(std::move(t));
      Json per = Json::object();
      for (const auto& method : methods) {
        Json m = method_json(data, method, setting.label, eigen_at, gauss_jordan_seconds,
                             gauss_jordan_median);
        if (m["updates"].get<std::size_t>() > 0) per[method] = std::move(m);
      }
      by_setting[setting.label] = std::move(per);
    }
    summary["settings"] = std::move(table);
    summary["by_setting"] = std::move(by_setting);
    Json by_damping = Json::array();
    for (double d : dampings) {
      const auto& rows = eigen_by_damping[d];
      std::vector<double> norm;
      for (const EigenRow* row : rows) norm.push_back(row->exact_step_norm);
      by_damping.push_back(
          {{"damping", d},
           {"updates", rows.size()},
           {"exact_step_norm", to_json(describe(norm))},
           {"damping_over_lambda_max", to_json(describe(damping_over_lambda_max(rows)))}});
    }
    summary["by_damping"] = std::move(by_damping);
  }

  // Which methods bench_inversion did not run at every compared update, in its words.
  if (data.run.is_object() && data.run.contains("method_schedule")) {
    summary["method_schedule"] = data.run["method_schedule"];
  }
  if (data.run.is_object() && data.run.contains("cross_check")) {
    summary["cross_check"] = data.run["cross_check"];
  }
  if (data.has_cross_check) {
    std::vector<double> step_difference, lambda_difference;
    std::size_t checked = 0;
    for (const auto& row : eigen_first) {
      if (!std::isfinite(row.cross_check_step_difference)) continue;
      ++checked;
      step_difference.push_back(row.cross_check_step_difference);
      lambda_difference.push_back(relative_error(row.lambda_max_exact, row.lambda_max_cross_check));
    }
    Json cc;
    cc["updates_checked"] = checked;
    cc["step_difference"] = to_json(describe(step_difference));
    cc["lambda_max_relative_difference"] = to_json(describe(lambda_difference));
    summary["reference_cross_check"] = std::move(cc);
  }

  std::vector<double> damping, lambda_exact, ratio;
  for (const auto& row : eigen_first) {
    damping.push_back(row.damping);
    lambda_exact.push_back(row.lambda_max_exact);
    ratio.push_back(row.lambda_max_exact > 0.0 ? row.damping / row.lambda_max_exact : std::nan(""));
  }
  summary["damping"] = to_json(describe(damping));
  summary["lambda_max_exact"] = to_json(describe(lambda_exact));
  Json dr = to_json(describe(ratio));
  dr["fraction_in_5_to_10_percent"] =
      number_or_null(fraction_within(ratio, kDampingBandLow, kDampingBandHigh));
  summary["damping_over_lambda_max"] = std::move(dr);

  Json estimators;
  estimators["power"] = estimator_json(eigen_first, &EigenRow::lambda_max_power,
                                       &EigenRow::power_operator_applications);
  estimators["lanczos"] = estimator_json(eigen_first, &EigenRow::lambda_max_lanczos,
                                         &EigenRow::lanczos_operator_applications);
  estimators["paper"] = estimator_json(eigen_first, &EigenRow::lambda_max_paper,
                                       &EigenRow::paper_operator_applications);
  summary["lambda_max_estimators"] = std::move(estimators);
  if (is_paper_regime(data)) summary["paper_figure3"] = paper_figure3_comparison(data);
  return summary;
}

}  // namespace fisherkit::analysis
