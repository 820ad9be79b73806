#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/output.hpp"
#include "fisherkit/analysis/runs.hpp"

namespace fisherkit::analysis {

RunsReport summarize_runs(const std::vector<std::filesystem::path>& folders,
                          const RunsOptions& options) {
  if (folders.empty()) throw InputError("no run folders given");
  if (options.out_dir.empty()) throw std::invalid_argument("summarize_runs: out_dir is required");
  if (options.window == 0) throw std::invalid_argument("summarize_runs: window must be positive");
  if (options.paper_reference && options.window != 100)
    throw std::invalid_argument(
        "summarize_runs: the paper's scores are best 100-episode averages, and window is " +
        std::to_string(options.window));
  // All folders are read before anything is written: one bad folder leaves old outputs intact.
  std::vector<RunData> runs;
  for (const auto& folder : folders) runs.push_back(read_run(folder));
  RunsReport report;
  report.analysis = analyze_runs(runs, options.window);
  report.summary = runs_summary_json(report.analysis, options.window, options.paper_reference);
  const auto& out = options.out_dir;
  const auto write = [&](const char* name, const std::string& content) {
    write_text_file(out / name, content);
    report.written.push_back(out / name);
  };
  write("runs.csv", runs_csv(report.analysis));
  write("groups.csv", groups_csv(report.analysis));
  write("summary.json", report.summary.dump(2) + "\n");
  write("summary.md", runs_markdown(report.analysis, options.window, options.paper_reference));
  if (options.figures) {
    const auto figures = draw_runs_figures(runs, report.analysis, out, options.gnuplot,
                                           options.window, options.paper_reference);
    report.written.insert(report.written.end(), figures.begin(), figures.end());
  }
  return report;
}

}  // namespace fisherkit::analysis
