// analyze: redraws the summaries and figures of fisherkit runs from the files they wrote.
//   analyze inversion DIR [--out DIR]        a bench_inversion folder
//   analyze runs RUN_DIR... --out DIR        `ngdqn train` run folders, or folders holding them
//                                            (a sweep folder: every run under it)
// Exit status: 0 done, 2 bad input (usage, missing or malformed files), 3 gnuplot missing or
// failed (the tables are written by then), 1 anything else (e.g. an output folder not writable).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "fisherkit/analysis/analysis.hpp"
#include "fisherkit/cli/checks.hpp"

namespace fa = fisherkit::analysis;

namespace {

void list(const std::vector<std::filesystem::path>& written) {
  for (const auto& f : written) std::cerr << "  wrote " << f.string() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"analyze: summaries and gnuplot figures (PNG and SVG) from fisherkit run outputs"};
  app.require_subcommand(1);

  auto* inversion = app.add_subcommand(
      "inversion", "Summary (summary.json, summary.md) and figures of a bench_inversion folder");
  std::string inversion_dir;
  std::string inversion_out;
  bool inversion_no_figures = false;
  std::string gnuplot = "gnuplot";
  std::size_t window = 100;
  inversion->add_option("DIR", inversion_dir, "bench_inversion output folder")->required();
  inversion->add_option("--out", inversion_out, "output folder (default: DIR itself)");
  inversion->add_flag("--no-figures", inversion_no_figures, "tables only; gnuplot not needed");
  inversion->add_option("--gnuplot", gnuplot, "gnuplot executable")->capture_default_str();
  inversion->add_option("--window", window, "moving-average window in updates")
      ->capture_default_str()
      ->check(fisherkit::cli::integer_at_least(1));

  auto* runs = app.add_subcommand(
      "runs", "Best 100-episode averages, training curves and box plots of ngdqn train runs");
  std::vector<std::string> run_dirs;
  std::string runs_out;
  bool runs_no_figures = false;
  runs->add_option("RUN_DIR", run_dirs,
                   "one or more run folders, or folders holding run folders (a sweep folder)")
      ->required();
  runs->add_option("--out", runs_out, "output folder")->required();
  runs->add_flag("--no-figures", runs_no_figures, "tables only; gnuplot not needed");
  runs->add_option("--gnuplot", gnuplot, "gnuplot executable")->capture_default_str();
  runs->add_option("--window", window, "scoring and moving-average window in episodes (Gym: 100)")
      ->capture_default_str()
      ->check(fisherkit::cli::integer_at_least(1));
  bool runs_paper = false;
  runs->add_flag("--paper-reference", runs_paper,
                 "set the paper's Figure 2 scores (ngdqn.md §7) beside the groups it ran: a "
                 "column in summary.md, \"paper\" in summary.json, markers in the box plot");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "analyze: " << e.what() << "\nRun 'analyze --help' for usage.\n";
    return 2;
  }

  try {
    if (inversion->parsed()) {
      fa::InversionOptions options;
      options.out_dir = inversion_out;
      options.figures = !inversion_no_figures;
      options.gnuplot.executable = gnuplot;
      options.moving_average_window = window;
      const auto report = fa::summarize_inversion(inversion_dir, options);
      list(report.written);
      std::cout << report.markdown;
    } else {
      fa::RunsOptions options;
      options.out_dir = runs_out;
      options.figures = !runs_no_figures;
      options.gnuplot.executable = gnuplot;
      options.window = window;
      options.paper_reference = runs_paper;
      if (runs_paper && window != 100) {
        std::cerr << "analyze: --paper-reference compares best 100-episode averages, the paper's "
                     "score; --window is "
                  << window << "\n";
        return 2;
      }
      const auto folders = fa::expand_run_folders({run_dirs.begin(), run_dirs.end()});
      const auto report = fa::summarize_runs(folders, options);
      for (const auto& r : report.analysis.runs) {
        if (!r.reported_agrees) {
          std::cerr << "analyze: warning: " << r.label
                    << ": summary.json's best_100_episode_average ("
                    << fa::format_double(*r.reported_best_average)
                    << ") differs from the value recomputed from episodes.csv ("
                    << fa::format_double(*r.best_average) << ")\n";
        }
      }
      list(report.written);
      std::cout << fa::runs_markdown(report.analysis, window, runs_paper);
    }
  } catch (const fa::InputError& e) {
    std::cerr << "analyze: bad input: " << e.what() << "\n";
    return 2;
  } catch (const fa::PlotError& e) {
    std::cerr << "analyze: figures failed (the tables were written): " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "analyze: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
