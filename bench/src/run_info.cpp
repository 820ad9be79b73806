#include "fisherkit/bench/run_info.hpp"

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/versions.hpp"

#include <H5public.h>

#include <fstream>

namespace fisherkit::bench {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const auto start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? std::string("unknown") : line.substr(start);
  }
  return "unknown";
}

nlohmann::json library_versions() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return {
      {"eigen", solvers::eigen_version()},
      {"cholmod", solvers::cholmod_version()},
      {"suitesparse", solvers::suitesparse_version()},
      {"blas", solvers::blas_version()},
      {"hdf5", std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release)},
      {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                            std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                            std::to_string(NLOHMANN_JSON_VERSION_PATCH)},
      {"compiler", std::string(__VERSION__)},
  };
}

}  // namespace fisherkit::bench
