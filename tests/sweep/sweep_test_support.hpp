#pragma once
// Shared by the sweep command's tests: specs written to files, the sweep tool run as a user runs
// it, run folders read back, and bounded waiting.
#include "fisherkit/test_support/run_tool.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fisherkit::sweep_test {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::read_file;
using test_support::run_tool;
using test_support::ToolRun;
using test_support::write_file;

inline fs::path write_spec(const fs::path& file, const json& spec) {
  write_file(file, spec.dump(2));
  return file;
}

inline ToolRun sweep(const std::vector<std::string>& args) {
  return run_tool("sweep", args);
}

inline json read_json(const fs::path& file) {
  return json::parse(read_file(file));
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

/// Rows of a run's episodes.csv (header excluded).
inline std::vector<std::string> episode_rows(const fs::path& run) {
  auto rows = lines_of(read_file(run / "episodes.csv"));
  if (!rows.empty()) rows.erase(rows.begin());
  return rows;
}

/// Polls `done` every 50 ms for at most `seconds`; true once it holds.
inline bool wait_for(const std::function<bool()>& done, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return done();
}

/// True when no process holds the run's lock (its training has ended).
inline bool lock_free(const fs::path& run) {
  const int fd = ::open((run / "sweep.lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return true;
  const bool free = ::flock(fd, LOCK_SH | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

inline std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace fisherkit::sweep_test
