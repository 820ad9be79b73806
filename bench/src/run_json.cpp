#include "fisherkit/bench/run_json.hpp"

#include "fisherkit/bench/run_info.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace fisherkit::bench {

nlohmann::ordered_json run_json(const RunSettings& s, std::optional<std::int64_t> updates,
                                std::optional<double> wall_seconds) {
  nlohmann::ordered_json j;
  j["tool"] = "bench_inversion";
  j["mode"] = s.mode;
  j["preset"] = s.preset;
  j["env"] = s.env;
  j["episodes"] = s.episodes;
  j["stepper"] = s.stepper;
  j["damping"] = s.damping;
  j["solver_rtol"] = s.solver_rtol;
  j["maxit"] = s.maxit;
  j["seed"] = s.seed;
  j["every"] = s.every;
  if (s.mode == "replay") j["replay"] = s.replay;
  j["layers"] = s.layers;
  j["activation"] = s.activation;
  j["batch_size"] = s.batch_size;
  j["memory_size"] = s.memory_size;
  j["learning_rate"] = s.learning_rate;
  j["reference_step"] = "symmetric eigendecomposition of the explicit F";
  j["timing"] =
      "seconds per solve from (net, theta, states, g, d) to x, including what each method builds "
      "(forward pass; explicit J and F; CHOLMOD numeric factorisation; layer-wise Gram)";
  j["updates"] = updates ? nlohmann::ordered_json(*updates) : nlohmann::ordered_json();
  j["wall_seconds"] =
      wall_seconds ? nlohmann::ordered_json(*wall_seconds) : nlohmann::ordered_json();
  j["cpu_model"] = cpu_model();
  j["git_revision"] = build_git_revision();
  j["library_versions"] = library_versions();
  return j;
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
