#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <system_error>

#include "fisherkit/analysis/csv.hpp"
#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/output.hpp"

#include <fisherkit/solvers/method_registry.hpp>

namespace fisherkit::analysis {

std::vector<std::string> inversion_method_order() {
  return solvers::method_names();
}

bool is_krylov_method(const std::string& method) {
  const solvers::MethodInfo* info = solvers::find_method(method);
  return info != nullptr && info->iterative();
}

namespace {
// "s12" -> 12; labels of another form (a number too long for a long among them: a corrupt or
// hand-made file) sort after, in order of appearance.
long setting_index(const std::string& label) {
  if (label.size() < 2 || label[0] != 's') return -1;
  long v = 0;
  for (std::size_t i = 1; i < label.size(); ++i) {
    if (label[i] < '0' || label[i] > '9') return -1;
    if (v > (std::numeric_limits<long>::max() - 9) / 10) return -1;
    v = 10 * v + (label[i] - '0');
  }
  return v;
}
}  // namespace

std::vector<SettingInfo> InversionData::settings() const {
  std::vector<SettingInfo> out;
  for (const auto& row : per_update) {
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const SettingInfo& s) { return s.label == row.setting; });
    if (it == out.end()) {
      out.push_back({row.setting, std::nan(""), std::nan(""), row.damping});
      it = out.end() - 1;
    }
    if (std::isnan(it->rtol) && std::isfinite(row.rtol)) {
      it->rtol = row.rtol;
      it->maxit = row.maxit;
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const SettingInfo& a, const SettingInfo& b) {
    const long ia = setting_index(a.label), ib = setting_index(b.label);
    if (ia < 0 || ib < 0) return ia >= 0 && ib < 0;
    return ia < ib;
  });
  return out;
}

std::vector<double> InversionData::dampings() const {
  std::vector<double> out;
  for (const auto& row : eigen)
    if (std::find(out.begin(), out.end(), row.damping) == out.end()) out.push_back(row.damping);
  return out;
}

std::vector<std::string> InversionData::methods() const {
  std::vector<std::string> present;
  for (const auto& row : per_update) {
    if (std::find(present.begin(), present.end(), row.method) == present.end()) {
      present.push_back(row.method);
    }
  }
  std::vector<std::string> ordered;
  for (const auto& m : inversion_method_order()) {
    if (std::find(present.begin(), present.end(), m) != present.end()) ordered.push_back(m);
  }
  for (const auto& m : present) {
    if (std::find(ordered.begin(), ordered.end(), m) == ordered.end()) ordered.push_back(m);
  }
  return ordered;
}

InversionData read_inversion(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    throw InputError(folder.string() + ": not a folder (expected a bench_inversion output folder)");
  }
  InversionData data;
  data.folder = folder;

  const auto per_update =
      CsvTable::read(folder / "per_update.csv",
                     {"update", "episode", "method", "step_norm", "angle_to_exact",
                      "relative_residual", "iterations", "operator_applications", "seconds"});
  const std::size_t c_update = per_update.column("update");
  const std::size_t c_episode = per_update.column("episode");
  const std::size_t c_method = per_update.column("method");
  const std::size_t c_norm = per_update.column("step_norm");
  const std::size_t c_angle = per_update.column("angle_to_exact");
  const std::size_t c_residual = per_update.column("relative_residual");
  const std::size_t c_iterations = per_update.column("iterations");
  const std::size_t c_ops = per_update.column("operator_applications");
  const std::size_t c_seconds = per_update.column("seconds");
  const bool has_cc_angle = per_update.has_column("angle_to_cross_check");
  const bool has_settings = per_update.has_column("setting") && per_update.has_column("rtol") &&
                            per_update.has_column("maxit") && per_update.has_column("damping");
  for (std::size_t r = 0; r < per_update.rows(); ++r) {
    UpdateRow row;
    row.update = per_update.integer(r, c_update);
    row.episode = per_update.integer(r, c_episode);
    row.method = per_update.text(r, c_method);
    if (row.method.empty()) {
      throw InputError(per_update.file().string() + ":" + std::to_string(per_update.line(r)) +
                       ": column 'method': empty field");
    }
    row.step_norm = per_update.number(r, c_norm);
    row.angle_to_exact = per_update.number(r, c_angle);
    row.relative_residual = per_update.number(r, c_residual);
    row.iterations = per_update.number(r, c_iterations);
    row.operator_applications = per_update.number(r, c_ops);
    row.seconds = per_update.number(r, c_seconds);
    if (has_cc_angle)
      row.angle_to_cross_check = per_update.number(r, per_update.column("angle_to_cross_check"));
    if (has_settings) {
      row.setting = per_update.text(r, per_update.column("setting"));
      if (row.setting.empty()) {
        throw InputError(per_update.file().string() + ":" + std::to_string(per_update.line(r)) +
                         ": column 'setting': empty field");
      }
      row.rtol = per_update.number(r, per_update.column("rtol"));
      row.maxit = per_update.number(r, per_update.column("maxit"));
      row.damping = per_update.number(r, per_update.column("damping"));
      // Dampings key the pairing with eigen.csv; bench_inversion writes only finite d > 0.
      if (!(std::isfinite(row.damping) && row.damping > 0)) {
        throw InputError(per_update.file().string() + ":" + std::to_string(per_update.line(r)) +
                         ": column 'damping': must be finite and > 0");
      }
    }
    data.per_update.push_back(std::move(row));
  }

  const auto eigen = CsvTable::read(
      folder / "eigen.csv",
      {"update", "damping", "lambda_max_exact", "lambda_max_power", "lambda_max_lanczos",
       "lambda_max_paper", "power_operator_applications", "lanczos_operator_applications",
       "paper_operator_applications", "exact_step_norm"});
  const std::size_t e_update = eigen.column("update");
  const std::size_t e_damping = eigen.column("damping");
  const std::size_t e_exact = eigen.column("lambda_max_exact");
  const std::size_t e_power = eigen.column("lambda_max_power");
  const std::size_t e_lanczos = eigen.column("lambda_max_lanczos");
  const std::size_t e_paper = eigen.column("lambda_max_paper");
  const std::size_t e_power_ops = eigen.column("power_operator_applications");
  const std::size_t e_lanczos_ops = eigen.column("lanczos_operator_applications");
  const std::size_t e_paper_ops = eigen.column("paper_operator_applications");
  const std::size_t e_step = eigen.column("exact_step_norm");
  const bool has_cc =
      eigen.has_column("lambda_max_cross_check") && eigen.has_column("cross_check_step_difference");
  // One row per (update, damping): a study of several dampings has one per damping.
  std::map<std::pair<std::int64_t, double>, std::size_t> seen;
  std::map<std::int64_t, double> first_damping;
  for (std::size_t r = 0; r < eigen.rows(); ++r) {
    EigenRow row;
    row.update = eigen.integer(r, e_update);
    row.damping = eigen.number(r, e_damping);
    if (!(std::isfinite(row.damping) && row.damping > 0)) {
      throw InputError(eigen.file().string() + ":" + std::to_string(eigen.line(r)) +
                       ": column 'damping': must be finite and > 0");
    }
    if (const auto [it, fresh] = seen.emplace(std::pair{row.update, row.damping}, eigen.line(r));
        !fresh) {
      throw InputError(eigen.file().string() + ":" + std::to_string(eigen.line(r)) + ": update " +
                       std::to_string(row.update) + " at damping " + format_short(row.damping) +
                       " already given on line " + std::to_string(it->second));
    }
    first_damping.emplace(row.update, row.damping);
    row.lambda_max_exact = eigen.number(r, e_exact);
    row.lambda_max_power = eigen.number(r, e_power);
    row.lambda_max_lanczos = eigen.number(r, e_lanczos);
    row.lambda_max_paper = eigen.number(r, e_paper);
    row.power_operator_applications = eigen.number(r, e_power_ops);
    row.lanczos_operator_applications = eigen.number(r, e_lanczos_ops);
    row.paper_operator_applications = eigen.number(r, e_paper_ops);
    row.exact_step_norm = eigen.number(r, e_step);
    if (has_cc) {
      row.lambda_max_cross_check = eigen.number(r, eigen.column("lambda_max_cross_check"));
      row.cross_check_step_difference =
          eigen.number(r, eigen.column("cross_check_step_difference"));
    }
    data.eigen.push_back(row);
  }

  data.has_cross_check = has_cc_angle && has_cc;
  // A folder from before the setting columns: every row was solved at its update's one damping.
  if (!has_settings) {
    for (UpdateRow& row : data.per_update) {
      const auto d = first_damping.find(row.update);
      if (d != first_damping.end()) row.damping = d->second;
    }
  }

  const auto run_json = folder / "run.json";
  if (std::filesystem::exists(run_json, ec)) {
    std::ifstream in(run_json);
    if (!in) throw InputError(run_json.string() + ": cannot be opened for reading");
    try {
      data.run = nlohmann::ordered_json::parse(in);
    } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range: 1e999
      throw InputError(run_json.string() + ": not valid JSON: " + e.what());
    }
  }
  return data;
}

}  // namespace fisherkit::analysis
