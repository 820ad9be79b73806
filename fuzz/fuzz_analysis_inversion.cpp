// Fuzz target: what `analyze inversion` reads (analysis/src/inversion_read.cpp and csv.cpp): a
// bench_inversion folder of per_update.csv, eigen.csv and run.json, given as one input split at
// NUL bytes (a missing part: the file is absent). Bad input must be an InputError naming the
// file; what is read is summarised (summary.json and summary.md in memory) without a crash.
#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/inversion.hpp"
#include "fuzz_support.hpp"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fa = fisherkit::analysis;
  const auto parts = fisherkit::fuzz::split_input(data, size, 3);
  const auto folder = fisherkit::fuzz::scratch() / "inversion";
  std::filesystem::remove_all(folder);
  const char* names[] = {"per_update.csv", "eigen.csv", "run.json"};
  for (std::size_t i = 0; i < parts.size(); ++i)
    fisherkit::fuzz::write_input(std::string("inversion/") + names[i], parts[i]);
  try {
    const fa::InversionData d = fa::read_inversion(folder);
    const auto summary = fa::inversion_summary(d);
    const std::string md = fa::inversion_markdown(summary);
    (void)summary.dump();
    (void)md;
  } catch (const fa::InputError& e) {
    fisherkit::fuzz::refused(e.what());
  }
  return 0;
}
