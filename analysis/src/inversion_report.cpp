#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/output.hpp"

namespace fisherkit::analysis {

InversionReport summarize_inversion(const std::filesystem::path& folder,
                                    const InversionOptions& options) {
  // Everything is read and computed before the first file is written, so bad input leaves an
  // existing summary untouched.
  const InversionData data = read_inversion(folder);
  InversionReport report;
  report.summary = inversion_summary(data);
  report.markdown = inversion_markdown(report.summary);
  const auto out = options.out_dir.empty() ? folder : options.out_dir;
  write_text_file(out / "summary.json", report.summary.dump(2) + "\n");
  report.written.push_back(out / "summary.json");
  write_text_file(out / "summary.md", report.markdown);
  report.written.push_back(out / "summary.md");
  if (options.figures) {
    const auto figures =
        draw_inversion_figures(data, out, options.gnuplot, options.moving_average_window);
    report.written.insert(report.written.end(), figures.begin(), figures.end());
  }
  return report;
}

}  // namespace fisherkit::analysis
