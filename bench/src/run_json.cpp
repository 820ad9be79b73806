#include "fisherkit/bench/run_json.hpp"

#include "fisherkit/bench/regime.hpp"
#include "fisherkit/bench/run_info.hpp"
#include "fisherkit/fisher/build_json.hpp"

#include <fisherkit/solvers/blas.hpp>
#include <fisherkit/solvers/field_table_json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace fisherkit::bench {

namespace {
// What run_json writes besides the settings.
constexpr std::string_view kInfoKeys[] = {
    "tool",         "reference_step", "timing",           "method_schedule",
    "cross_check",  "updates",        "wall_seconds",     "cpu_model",
    "blas_threads", "git_revision",   "library_versions", "build",
    "settings"};

// Settings that run.json files written before them lack; such a file reads as the defaults.
constexpr std::string_view kLaterSettings[] = {"cross_check_max_params",
                                               "dense_every_update_max_params",
                                               "dense_every",
                                               "dense_max_params",
                                               "memory_budget_gib",
                                               "regime",
                                               "init"};

constexpr double kBytesPerGib = 1024.0 * 1024.0 * 1024.0;

template <class E>
std::vector<E> parse_list(const std::string& text, const solvers::Interval& range) {
  const auto quoted = [&](const std::string& item) {
    return "element '" + item + "' of '" + text + "'";
  };
  if (text.empty()) throw std::invalid_argument("empty list (expected values like 1,2,3)");
  std::vector<E> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw std::invalid_argument("empty element in '" + text + "'");
    E v{};
    std::size_t used = 0;
    try {
      if constexpr (std::is_floating_point_v<E>) {
        v = std::stod(item, &used);
      } else {
        const long long x = std::stoll(item, &used);
        if (x < std::numeric_limits<E>::min() || x > std::numeric_limits<E>::max()) used = 0;
        v = static_cast<E>(x);
      }
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || used == 0) {
      throw std::invalid_argument(quoted(item) + " is not " +
                                  (std::is_integral_v<E> ? "an integer" : "a number"));
    }
    if constexpr (std::is_floating_point_v<E>) {
      if (!std::isfinite(v)) throw std::invalid_argument(quoted(item) + " is not a finite number");
    }
    if (!solvers::detail::in_range(v, range))
      throw std::invalid_argument(quoted(item) + " must be " + range.describe());
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw std::invalid_argument(quoted(item) + " is given twice");
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

void set_list_setting(RunSettings& s, std::string_view name, const std::string& text) {
  if (std::find(std::begin(list_settings), std::end(list_settings), name) ==
      std::end(list_settings))
    throw std::invalid_argument("'" + std::string(name) + "' is not a list setting");
  solvers::for_each_field<RunSettings>([&](const auto& f) {
    if (f.name != name) return;
    using T = std::decay_t<decltype(s.*(f.member))>;
    if constexpr (solvers::detail::is_vector<T>::value) {
      s.*(f.member) = parse_list<typename T::value_type>(text, f.range);
    }
  });
}

StudyOptions study_options(const RunSettings& s) {
  StudyOptions o;
  o.axes = {s.solver_rtol, s.maxit, s.damping};
  o.seed = s.seed;
  o.reference.cross_check_max_params = s.cross_check_max_params;
  o.dense.every_update_max_params = s.dense_every_update_max_params;
  o.dense.every = s.dense_every;
  o.dense.max_params = s.dense_max_params;
  o.dense.memory_bytes = s.memory_budget_gib * kBytesPerGib;
  validate(o);
  return o;
}

nlohmann::ordered_json run_json(const RunSettings& s, const StudyPlan& plan,
                                std::optional<std::int64_t> updates,
                                std::optional<double> wall_seconds) {
  nlohmann::ordered_json j;
  j["tool"] = "bench_inversion";
  solvers::fields_to_json(s, j);
  if (s.mode != "replay") j.erase("replay");
  nlohmann::ordered_json table = nlohmann::ordered_json::array();
  for (const StudySetting& setting : study_settings({s.solver_rtol, s.maxit, s.damping})) {
    table.push_back({{"setting", setting_label(setting.index)},
                     {"rtol", setting.krylov.rtol},
                     {"maxit", setting.krylov.maxit},
                     {"damping", setting.damping}});
  }
  j["settings"] = std::move(table);
  j["reference_step"] =
      "eigendecomposition of the m x m Gram matrix J J^T (Woodbury identity), one step of "
      "iterative refinement";
  nlohmann::ordered_json schedule = nlohmann::ordered_json::object();
  for (const MethodPlan& m : plan.methods) {
    schedule[std::string(to_string(m.method))] = {
        {"schedule", m.schedule()}, {"every", m.every}, {"reason", m.reason}};
  }
  j["method_schedule"] = std::move(schedule);
  j["cross_check"] = {{"method", "symmetric eigendecomposition of the explicit p x p F"},
                      {"enabled", !plan.cross_check.skipped()},
                      {"schedule", plan.cross_check.schedule()},
                      {"every", plan.cross_check.every},
                      {"reason", plan.cross_check.reason}};
  j["timing"] =
      "seconds per solve from (net, theta, states, g, d) to x, including what each method builds "
      "(forward pass; explicit J and F; CHOLMOD numeric factorisation; layer-wise Gram)";
  j["updates"] = updates ? nlohmann::ordered_json(*updates) : nlohmann::ordered_json();
  j["wall_seconds"] =
      wall_seconds ? nlohmann::ordered_json(*wall_seconds) : nlohmann::ordered_json();
  j["cpu_model"] = cpu_model();
  // Timings depend on it; replays read it as a description, not as a setting to repeat.
  j["blas_threads"] = solvers::blas_threads();
  j["git_revision"] = build_git_revision();
  j["library_versions"] = library_versions();
  j["build"] = fisher::build_json();
  return j;
}

RunSettings run_settings_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("run.json must hold a JSON object");
  for (const auto& [key, value] : j.items()) {
    bool known = solvers::has_field<RunSettings>(key);
    for (std::string_view info : kInfoKeys) known = known || key == info;
    if (!known) throw std::invalid_argument("run.json: unknown key '" + key + "'");
  }
  nlohmann::json settings = j;
  const bool replay = j.contains("mode") && j["mode"] == "replay";
  if (!replay && !settings.contains("replay")) settings["replay"] = "";
  const nlohmann::ordered_json defaults = [] {
    nlohmann::ordered_json d;
    solvers::fields_to_json(RunSettings{}, d);
    return d;
  }();
  for (std::string_view key : kLaterSettings) {
    const std::string k(key);
    if (!settings.contains(k)) settings[k] = defaults[k];
  }
  for (std::string_view key : list_settings) {
    const std::string k(key);
    if (settings.contains(k) && settings[k].is_number())
      settings[k] = nlohmann::json::array({settings[k]});
  }
  RunSettings s;
  try {
    solvers::fields_from_json(settings, s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("run.json: ") + e.what());
  }
  const auto errors = solvers::range_errors(s);
  if (!errors.empty()) throw std::invalid_argument("run.json: " + errors.front());
  try {
    validate(SettingAxes{s.solver_rtol, s.maxit, s.damping});
    if (s.damping.empty()) throw std::invalid_argument("no damping to compare");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("run.json: ") + e.what());
  }
  if (s.mode != "train" && s.mode != "replay")
    throw std::invalid_argument("run.json: mode must be train or replay, not '" + s.mode + "'");
  try {
    (void)find_regime(s.regime);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("run.json: ") + e.what());
  }
  if (s.init != "unknown") {
    try {
      (void)fisher::init_from_string(s.init);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("run.json: init: ") + e.what() + " or \"unknown\"");
    }
  }
  return s;
}

void write_json_atomically(const std::filesystem::path& path, const nlohmann::ordered_json& value) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out)
      throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    out << value.dump(2) << '\n';
    out.flush();
    if (!out) throw std::runtime_error("writing " + tmp.string() + " failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot replace " + path.string() + ": " + ec.message());
}

}  // namespace fisherkit::bench
