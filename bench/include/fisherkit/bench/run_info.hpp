#pragma once
// Where and with what a run was made, for run.json and benchmark contexts.

#include <nlohmann/json.hpp>

#include <string>

namespace fisherkit::bench {

/// The `model name` of the first processor in /proc/cpuinfo, or "unknown".
std::string cpu_model();

/// `git describe --always --dirty` of the source tree when this library was built ("" outside a
/// git checkout). Regenerated at every build, so it names the code that is running.
std::string build_git_revision();

/// The versions of the numerical and I/O libraries compiled in: eigen, cholmod, suitesparse,
/// hdf5, nlohmann_json, compiler.
nlohmann::json library_versions();

}  // namespace fisherkit::bench
