#pragma once
// Shared by the fuzz targets: the readers under test take paths, so each input is written to a
// file of this process's own (in /dev/shm when it exists) and read back from there. Multi-file
// inputs (a run folder) are split at NUL bytes, which no text file of a run holds.
//
// A target calls the reader and catches only the errors the reader documents for bad input; any
// other exception escapes and aborts, so libFuzzer (and the replay driver) report it as a crash,
// like a sanitizer report, a hang or a leak.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace fisherkit::fuzz {

/// This process's scratch folder, created on first use and removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    auto d = base / ("fisherkit_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    static const std::filesystem::path removed_at_exit = d;
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(removed_at_exit, ignored);
    });
    return d;
  }();
  return dir;
}

/// Writes `bytes` to scratch()/name (replacing it) and returns its path.
inline std::string write_input(const std::string& name, std::string_view bytes) {
  const auto path = scratch() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path.string();
}

/// Splits the input at NUL bytes into at most `parts` pieces (the last one keeps any further NUL).
inline std::vector<std::string_view> split_input(const std::uint8_t* data, std::size_t size,
                                                 std::size_t parts) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> out;
  while (out.size() + 1 < parts) {
    const auto nul = rest.find('\0');
    if (nul == std::string_view::npos) break;
    out.push_back(rest.substr(0, nul));
    rest.remove_prefix(nul + 1);
  }
  out.push_back(rest);
  return out;
}

/// The message of the last refused input (the replay driver prints it).
inline std::string& last_refusal() {
  static std::string message;
  return message;
}

inline void refused(const char* what) {
  last_refusal() = what;
}

}  // namespace fisherkit::fuzz
