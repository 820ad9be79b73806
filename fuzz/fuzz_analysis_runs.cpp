// Fuzz target: what `analyze runs` reads (analysis/src/runs_read.cpp and csv.cpp): an
// `ngdqn train` folder of config.json, episodes.csv and summary.json, given as one input split
// at NUL bytes (a missing part: the file is absent). Bad input must be an InputError naming the
// file; a folder that is read is analysed (runs.csv, groups.csv, summary.json, summary.md in
// memory) without a crash, alone and beside a copy of itself.
#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "fuzz_support.hpp"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fa = fisherkit::analysis;
  const auto parts = fisherkit::fuzz::split_input(data, size, 3);
  const auto folder = fisherkit::fuzz::scratch() / "run";
  std::filesystem::remove_all(folder);
  const char* names[] = {"config.json", "episodes.csv", "summary.json"};
  for (std::size_t i = 0; i < parts.size(); ++i)
    fisherkit::fuzz::write_input(std::string("run/") + names[i], parts[i]);
  try {
    const fa::RunData run = fa::read_run(folder);
    for (const std::size_t window : {std::size_t{1}, std::size_t{3}, std::size_t{100}}) {
      const fa::RunsAnalysis a = fa::analyze_runs({run, run}, window);
      (void)fa::runs_summary_json(a, window).dump();
      (void)fa::runs_csv(a);
      (void)fa::groups_csv(a);
      (void)fa::runs_markdown(a, window);
    }
  } catch (const fa::InputError& e) {
    fisherkit::fuzz::refused(e.what());
  }
  return 0;
}
