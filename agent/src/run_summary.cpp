#include "fisherkit/agent/run_summary.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace fisherkit::agent {

nlohmann::json run_summary(const Trainer& t, const std::string& status,
                           const std::string& message) {
  const Config& c = t.config();
  const UpdateTiming timing = t.timing();
  nlohmann::json j;
  j["preset"] = c.preset;
  j["env"] = c.env;
  j["seed"] = c.seed;
  j["algorithm"] = to_string(c.algorithm);
  j["solver"] = c.algorithm == Algorithm::ngdqn ? c.solver : "adam";
  j["status"] = status;
  j["message"] = message;
  j["episodes"] = t.episodes_done();
  j["total_steps"] = t.total_steps();
  j["updates"] = t.updates();
  j["wall_seconds"] = t.wall_seconds();
  const auto best = t.best_100();
  j["best_100_episode_average"] = best ? nlohmann::json(*best) : nlohmann::json(nullptr);
  double sum = 0;
  for (const auto& r : t.history()) sum += r.ret;
  j["mean_return"] = t.history().empty()
                         ? nlohmann::json(nullptr)
                         : nlohmann::json(sum / static_cast<double>(t.history().size()));
  j["mean_update_seconds"] = timing.mean_update_seconds;
  j["mean_solve_seconds"] = timing.mean_solve_seconds;
  j["mean_solver_iterations"] = timing.mean_solver_iterations;
  return j;
}

void write_json_file(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << j.dump(2) << '\n';
    if (!out) throw std::runtime_error("error writing " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace fisherkit::agent
