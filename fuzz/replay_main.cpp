// The replay driver: without libFuzzer, feeds files to a fuzz target's LLVMFuzzerTestOneInput, as
// the regression tests of the regular build do. Arguments are files or folders (every regular
// file directly inside, in name order). Prints one line per file: "refused: <message>" or
// "accepted". A crash, a sanitizer report or an escaping exception ends the process abnormally,
// which fails the test.
#include "fuzz_support.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path arg(argv[i]);
    if (std::filesystem::is_directory(arg)) {
      std::vector<std::filesystem::path> inside;
      for (const auto& e : std::filesystem::directory_iterator(arg))
        if (e.is_regular_file() && e.path().filename() != "README.md") inside.push_back(e.path());
      std::sort(inside.begin(), inside.end());
      files.insert(files.end(), inside.begin(), inside.end());
    } else {
      files.push_back(arg);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "replay: no input files\n");
    return 2;
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "replay: cannot read %s\n", f.c_str());
      return 2;
    }
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    fisherkit::fuzz::last_refusal().clear();
    std::printf("%s (%zu bytes): ", f.filename().c_str(), bytes.size());
    std::fflush(stdout);
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    const std::string& why = fisherkit::fuzz::last_refusal();
    std::printf("%s\n", why.empty() ? "accepted" : ("refused: " + why).c_str());
  }
  std::printf("replay: %zu inputs, no crash\n", files.size());
  return 0;
}
