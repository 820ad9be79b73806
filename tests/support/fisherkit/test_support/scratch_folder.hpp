#pragma once
// A fresh, empty folder for the running test, removed afterwards. CTest runs every test in its own
// process and several at once, so the name carries the test's full name and the process id: no two
// live tests can share a file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

namespace fisherkit::test_support {

/// "<suite>_<test>" of the running test, with every character a file name may not hold as '_'.
inline std::string current_test_slug() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name =
      info == nullptr ? "no_test" : std::string(info->test_suite_name()) + "_" + info->name();
  std::string slug;
  for (char c : name) slug += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return slug;
}

class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& area = "test")
      : path_(
            std::filesystem::temp_directory_path() /
            ("fisherkit_" + area + "_" + current_test_slug() + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::filesystem::path& file, const std::string& content) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << content;
}

inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace fisherkit::test_support
