#include "fisherkit/bench/run_json.hpp"

#include "fisherkit/bench/run_info.hpp"
#include "fisherkit/fisher/build_json.hpp"

#include <fisherkit/solvers/blas.hpp>
#include <fisherkit/solvers/field_table_json.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace fisherkit::bench {

namespace {
// What run_json writes besides the settings.
constexpr std::string_view kInfoKeys[] = {"tool",         "reference_step", "timing",
                                          "updates",      "wall_seconds",   "cpu_model",
                                          "blas_threads", "git_revision",   "library_versions",
                                          "build"};
}  // namespace

nlohmann::ordered_json run_json(const RunSettings& s, std::optional<std::int64_t> updates,
                                std::optional<double> wall_seconds) {
  nlohmann::ordered_json j;
  j["tool"] = "bench_inversion";
  solvers::fields_to_json(s, j);
  if (s.mode != "replay") j.erase("replay");
  j["reference_step"] = "symmetric eigendecomposition of the explicit F";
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
  RunSettings s;
  try {
    solvers::fields_from_json(settings, s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("run.json: ") + e.what());
  }
  const auto errors = solvers::range_errors(s);
  if (!errors.empty()) throw std::invalid_argument("run.json: " + errors.front());
  if (s.mode != "train" && s.mode != "replay")
    throw std::invalid_argument("run.json: mode must be train or replay, not '" + s.mode + "'");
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
