#include <cmath>
#include <fstream>
#include <system_error>

#include "fisherkit/analysis/csv.hpp"
#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/runs.hpp"

namespace fisherkit::analysis {
namespace {

nlohmann::ordered_json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be opened for reading");
  try {
    return nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range: 1e999
    throw InputError(file.string() + ": not valid JSON: " + e.what());
  }
}

std::string required_string(const nlohmann::ordered_json& config, const std::filesystem::path& file,
                            const char* key) {
  if (!config.contains(key)) throw InputError(file.string() + ": no \"" + key + "\" field");
  if (!config[key].is_string() || config[key].get<std::string>().empty()) {
    throw InputError(file.string() + ": \"" + key + "\" must be a non-empty string");
  }
  return config[key].get<std::string>();
}

}  // namespace

std::string RunData::label() const {
  const auto name = folder.filename().empty() ? folder.parent_path().filename() : folder.filename();
  return name.string();
}

RunData read_run(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    throw InputError(folder.string() + ": not a folder (expected an `ngdqn train` run folder)");
  }
  RunData run;
  run.folder = folder;
  const auto config_file = folder / "config.json";
  if (!std::filesystem::exists(config_file, ec)) {
    throw InputError(config_file.string() + ": no such file");
  }
  run.config = read_json(config_file);
  if (!run.config.is_object()) throw InputError(config_file.string() + ": not a JSON object");
  run.preset = required_string(run.config, config_file, "preset");
  run.env = required_string(run.config, config_file, "env");
  if (!run.config.contains("seed")) throw InputError(config_file.string() + ": no \"seed\" field");
  run.seed = run.config["seed"];

  const auto table = CsvTable::read(folder / "episodes.csv", {"episode", "steps", "return"});
  const std::size_t c_episode = table.column("episode");
  const std::size_t c_steps = table.column("steps");
  const std::size_t c_return = table.column("return");
  // Timing columns are informative only: an empty field means "not measured".
  const auto optional_column = [&](const char* name, std::vector<double>& into) {
    if (!table.has_column(name)) return;
    const std::size_t c = table.column(name);
    for (std::size_t r = 0; r < table.rows(); ++r) {
      into.push_back(table.text(r, c).empty() ? std::nan("") : table.number(r, c));
    }
  };
  for (std::size_t r = 0; r < table.rows(); ++r) {
    const auto episode = table.integer(r, c_episode);
    if (!run.episode.empty() && episode <= run.episode.back()) {
      throw InputError(table.file().string() + ":" + std::to_string(table.line(r)) + ": episode " +
                       std::to_string(episode) + " does not follow episode " +
                       std::to_string(run.episode.back()));
    }
    const double ret = table.number(r, c_return);
    if (!std::isfinite(ret)) {
      throw InputError(table.file().string() + ":" + std::to_string(table.line(r)) +
                       ": column 'return': not a finite number");
    }
    run.episode.push_back(episode);
    run.steps.push_back(table.number(r, c_steps));
    run.returns.push_back(ret);
  }
  optional_column("solve_seconds", run.solve_seconds);
  optional_column("wall_seconds", run.wall_seconds);

  const auto summary_file = folder / "summary.json";
  if (std::filesystem::exists(summary_file, ec)) {
    run.summary = read_json(summary_file);
    if (!run.summary.is_object()) throw InputError(summary_file.string() + ": not a JSON object");
  }
  return run;
}

}  // namespace fisherkit::analysis
