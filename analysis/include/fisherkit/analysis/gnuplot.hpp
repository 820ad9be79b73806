#pragma once
// Figures are drawn by writing a data file and a gnuplot script side by side and running gnuplot
// on the script in that folder, so the user can edit the .gp file and rerun `gnuplot NAME.gp`.
#include <filesystem>
#include <string>

namespace fisherkit::analysis {

struct GnuplotOptions {
  /// The gnuplot executable, looked up on PATH when it has no slash.
  std::string executable = "gnuplot";
  /// Image size in pixels for PNG and SVG.
  int width = 1600;
  int height = 1100;
};

/// True if `executable` can be run (`gnuplot --version` succeeds).
bool gnuplot_available(const std::string& executable = "gnuplot");

/// Runs `executable script` with the script's folder as working directory. PlotError naming the
/// script if gnuplot cannot be started, is killed or exits non-zero (with gnuplot's stderr).
void run_gnuplot(const std::filesystem::path& script, const std::string& executable = "gnuplot");

/// Quotes `text` as a gnuplot double-quoted string (titles, labels, file names).
std::string gnuplot_string(const std::string& text);

/// A whole script: `plot_commands` inside a loop over the two formats, so one run of the script
/// writes STEM.png (pngcairo) and STEM.svg (svg). The commands must not set terminal or output.
std::string wrap_png_and_svg(const std::string& stem, const std::string& plot_commands,
                             const GnuplotOptions& options);

}  // namespace fisherkit::analysis
