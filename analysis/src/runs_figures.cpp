#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "fisherkit/analysis/output.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "fisherkit/analysis/statistics.hpp"
#include "plot_style.hpp"

namespace fisherkit::analysis {
namespace {

using detail::faint;
using detail::solid;

std::vector<std::string> envs_of(const RunsAnalysis& analysis) {
  std::vector<std::string> envs;
  for (const auto& g : analysis.groups) {
    if (std::find(envs.begin(), envs.end(), g.env) == envs.end()) envs.push_back(g.env);
  }
  return envs;
}

// One colour per group label (the preset, plus its settings when runs differ by more than seeds)
// across every panel and figure.
std::map<std::string, std::size_t> preset_colours(const RunsAnalysis& analysis) {
  std::map<std::string, std::size_t> colours;
  std::vector<std::string> presets;
  for (const auto& p : kPresetOrder) presets.push_back(p);
  for (const auto& g : analysis.groups) {
    if (std::find(presets.begin(), presets.end(), g.label()) == presets.end()) {
      presets.push_back(g.label());
    }
  }
  for (std::size_t i = 0; i < presets.size(); ++i) colours[presets[i]] = i;
  return colours;
}

std::string layout(std::size_t panels) {
  const std::size_t cols = panels == 1 ? 1 : 2;
  const std::size_t rows = (panels + cols - 1) / cols;
  return std::to_string(rows) + "," + std::to_string(cols);
}

std::string quoted_data(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += (c == '"' ? '\'' : c);
  return out + "\"";
}

struct Curve {
  std::vector<double> mean, q1, q3;
  std::vector<std::size_t> runs;
};

// Per episode position, the spread across the group's runs of their moving averages; a position
// only some runs reached is summarised over those runs (the `runs` column says how many).
Curve group_curve(const std::vector<std::vector<double>>& averages) {
  Curve c;
  std::size_t longest = 0;
  for (const auto& a : averages) longest = std::max(longest, a.size());
  for (std::size_t i = 0; i < longest; ++i) {
    std::vector<double> at;
    for (const auto& a : averages) {
      if (i < a.size()) at.push_back(a[i]);
    }
    const Summary s = describe(at);
    c.mean.push_back(s.mean);
    c.q1.push_back(s.q1);
    c.q3.push_back(s.q3);
    c.runs.push_back(s.count);
  }
  return c;
}

}  // namespace

std::vector<std::filesystem::path> draw_runs_figures(const std::vector<RunData>& runs,
                                                     const RunsAnalysis& analysis,
                                                     const std::filesystem::path& out_dir,
                                                     const GnuplotOptions& gnuplot,
                                                     std::size_t window, bool paper_reference) {
  const auto envs = envs_of(analysis);
  const auto colours = preset_colours(analysis);
  const std::string w = std::to_string(window);
  std::vector<std::filesystem::path> written;
  const auto write = [&](const std::string& name, const std::string& content) {
    write_text_file(out_dir / name, content);
    written.push_back(out_dir / name);
  };
  const auto draw = [&](const std::string& stem) {
    run_gnuplot(out_dir / (stem + ".gp"), gnuplot.executable);
    written.push_back(out_dir / (stem + ".png"));
    written.push_back(out_dir / (stem + ".svg"));
  };

  std::vector<std::vector<double>> averages;
  for (const auto& run : runs) averages.push_back(moving_average(run.returns, window));

  // training_curves: one block per group (in analysis.groups order).
  std::string curves = "# Per (env, preset): the mean over seeds of each run's " + w +
                       "-episode moving average of the return, and its Q1 and Q3.\n"
                       "# Columns: episode mean q1 q3 runs. One block per group "
                       "(gnuplot: index N), separated by two blank lines.\n";
  for (std::size_t g = 0; g < analysis.groups.size(); ++g) {
    const auto& group = analysis.groups[g];
    std::vector<std::vector<double>> members;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      if (runs[r].env == group.env && runs[r].preset == group.preset &&
          analysis.runs[r].settings == group.settings) {
        members.push_back(averages[r]);
      }
    }
    const Curve c = group_curve(members);
    curves += "# index " + std::to_string(g) + ": " + group.env + " " + group.label() + "\n";
    for (std::size_t i = 0; i < c.mean.size(); ++i) {
      curves += std::to_string(i + 1) + " " + format_plot_value(c.mean[i]) + " " +
                format_plot_value(c.q1[i]) + " " + format_plot_value(c.q3[i]) + " " +
                std::to_string(c.runs[i]) + "\n";
    }
    curves += "\n\n";
  }
  write("training_curves.dat", curves);

  std::string s = "  set datafile missing NaN\n  set multiplot layout " + layout(envs.size()) +
                  " title " +
                  gnuplot_string("Training curves: mean over seeds of the " + w +
                                 "-episode moving average, band from Q1 to Q3\n") +
                  " font \",14\"\n";
  s += "  set grid\n  set xlabel \"episode\"\n  set ylabel \"return (" + w +
       "-episode moving average)\"\n  set key outside top center horizontal samplen 2 font "
       "\",10\"\n  set autoscale xfix\n";
  s += "  set style fill transparent solid 0.25 noborder\n";
  s += "  set offsets 0, 0, graph 0.04, graph 0.04\n";
  for (const auto& env : envs) {
    s += "  set title " + gnuplot_string(env) + "\n  plot \\\n";
    std::string bands, lines;
    for (std::size_t g = 0; g < analysis.groups.size(); ++g) {
      const auto& group = analysis.groups[g];
      if (group.env != env) continue;
      const std::size_t colour = colours.at(group.label());
      bands += "    'training_curves.dat' index " + std::to_string(g) +
               " using 1:3:4 with filledcurves lc rgb " + solid(colour) + " notitle, \\\n";
      lines += "    'training_curves.dat' index " + std::to_string(g) +
               " using 1:2 with lines lw 2 lc rgb " + solid(colour) + " title " +
               gnuplot_string(group.label() + " (" + std::to_string(group.runs) +
                              (group.runs == 1 ? " run)" : " runs)")) +
               ", \\\n";
    }
    s += bands + lines;
    s.erase(s.size() - 4);
    s += "\n";
  }
  s += "  unset multiplot\n";
  write("training_curves.gp", wrap_png_and_svg("training_curves", s, gnuplot));

  // training_runs: one block per run (in input order).
  std::string per_run = "# Each run's return per episode and its " + w +
                        "-episode moving average.\n# Columns: episode return moving_average. "
                        "One block per run (gnuplot: index N).\n";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    per_run += "# index " + std::to_string(r) + ": " + runs[r].label() + " " + runs[r].env + " " +
               runs[r].preset + "\n";
    for (std::size_t i = 0; i < runs[r].returns.size(); ++i) {
      per_run += std::to_string(i + 1) + " " + format_plot_value(runs[r].returns[i]) + " " +
                 format_plot_value(averages[r][i]) + "\n";
    }
    per_run += "\n\n";
  }
  write("training_runs.dat", per_run);
  s = "  set multiplot layout " + layout(envs.size()) + " title " +
      gnuplot_string("Training runs: each run's " + w + "-episode moving average\n") +
      " font \",14\"\n";
  s += "  set grid\n  set xlabel \"episode\"\n  set ylabel \"return (" + w +
       "-episode moving average)\"\n  set key outside top center horizontal samplen 2 font "
       "\",10\"\n  set autoscale xfix\n";
  s += "  set offsets 0, 0, graph 0.04, graph 0.04\n";
  for (const auto& env : envs) {
    s += "  set title " + gnuplot_string(env) + "\n  plot \\\n";
    std::vector<std::string> titled;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      if (runs[r].env != env) continue;
      const std::string& settings = analysis.runs[r].settings;
      const std::string label = settings.empty() ? runs[r].preset : runs[r].preset + " " + settings;
      const bool first = std::find(titled.begin(), titled.end(), label) == titled.end();
      if (first) titled.push_back(label);
      s += "    'training_runs.dat' index " + std::to_string(r) +
           " using 1:3 with lines lw 1.5 lc rgb " + solid(colours.at(label)) + " " +
           (first ? "title " + gnuplot_string(label) : std::string("notitle")) + ", \\\n";
    }
    s.erase(s.size() - 4);
    s += "\n";
  }
  s += "  unset multiplot\n";
  write("training_runs.gp", wrap_png_and_svg("training_runs", s, gnuplot));

  // best100_boxplot: one block per group of the scored runs' best averages.
  std::string boxes = "# The best " + w +
                      "-episode average of each run. Columns: preset best_average label. One "
                      "block per (env, preset) group (gnuplot: index N).\n";
  for (std::size_t g = 0; g < analysis.groups.size(); ++g) {
    const auto& group = analysis.groups[g];
    boxes += "# index " + std::to_string(g) + ": " + group.env + " " + group.label() + "\n";
    bool any = false;
    for (const auto& r : analysis.runs) {
      if (r.env != group.env || r.preset != group.preset || r.settings != group.settings ||
          !r.best_average)
        continue;
      boxes += group.preset + " " + format_plot_value(*r.best_average) + " " +
               quoted_data(r.label) + "\n";
      any = true;
    }
    // An empty block would shift the index of every later one.
    if (!any) boxes += group.preset + " NaN \"none\"\n";
    boxes += "\n\n";
  }
  write("best100_boxplot.dat", boxes);
  // The paper's scores in the same block order, so that a group's index finds its own.
  std::vector<std::optional<PaperScore>> paper(analysis.groups.size());
  if (paper_reference) {
    std::string rows =
        "# The paper's Figure 2 score of each group (../shared/reference/ngdqn.md §7). Columns: "
        "median low high (NaN: the paper has none). One block per group, as in "
        "best100_boxplot.dat.\n";
    for (std::size_t g = 0; g < analysis.groups.size(); ++g) {
      paper[g] = paper_score_for(analysis.groups[g], window);
      rows += "# index " + std::to_string(g) + ": " + analysis.groups[g].env + " " +
              analysis.groups[g].label() + "\n";
      rows += paper[g]
                  ? format_plot_value(paper[g]->median) + " " + format_plot_value(paper[g]->low) +
                        " " + format_plot_value(paper[g]->high) + "\n\n\n"
                  : std::string("NaN NaN NaN\n\n\n");
    }
    write("best100_paper.dat", rows);
  }
  s = "  set datafile missing NaN\n  set multiplot layout " + layout(envs.size()) + " title " +
      gnuplot_string("Best " + w +
                     "-episode average per run (box: median and IQR, whiskers: 1.5 IQR)\n") +
      " font \",14\"\n";
  s += "  set grid ytics\n  set ylabel \"best " + w +
       "-episode average return\"\n  unset key\n  set style boxplot outliers pointtype 7\n"
       "  set boxwidth 0.5\n  set style fill solid 0.3 border -1\n"
       "  set offsets 0, 0, graph 0.04, graph 0.04\n";
  for (const auto& env : envs) {
    std::vector<std::size_t> members;
    for (std::size_t g = 0; g < analysis.groups.size(); ++g) {
      if (analysis.groups[g].env == env && analysis.groups[g].scored_runs > 0) {
        members.push_back(g);
      }
    }
    s += "  set title " + gnuplot_string(env) + "\n";
    if (members.empty()) {
      s += "  set label 1 " + gnuplot_string("no run with " + w + " episodes") +
           " at graph 0.5,0.5 center\n  unset xtics\n  unset ytics\n"
           "  plot [0:1][0:1] 2 notitle\n  unset label 1\n  set xtics\n  set ytics\n";
      continue;
    }
    std::string tics;
    for (std::size_t k = 0; k < members.size(); ++k) {
      tics += (k ? ", " : "") + gnuplot_string(analysis.groups[members[k]].label()) + " " +
              std::to_string(k + 1);
    }
    std::string boxplots, points, references;
    for (std::size_t k = 0; k < members.size(); ++k) {
      const auto g = members[k];
      const std::size_t colour = colours.at(analysis.groups[g].label());
      boxplots += "    'best100_boxplot.dat' index " + std::to_string(g) + " using (" +
                  std::to_string(k + 1) + "):2 with boxplot lc rgb " + solid(colour) +
                  " notitle, \\\n";
      points += "    'best100_boxplot.dat' index " + std::to_string(g) + " using (" +
                std::to_string(k + 1) + "+0.15):2 with points pt 6 ps 1.2 lc rgb " +
                faint(colour, "40") + " notitle, \\\n";
      if (paper[g]) {
        // Left of the box, in black: the paper's median (diamond) and the spread it gives.
        references += "    'best100_paper.dat' index " + std::to_string(g) + " using (" +
                      std::to_string(k + 1) +
                      "-0.33):1:2:3 with yerrorbars pt 13 ps 1.6 lw 1.5 lc rgb \"black\" " +
                      (references.empty() ? "title \"paper (median and spread, ngdqn.md §7)\""
                                          : std::string("notitle")) +
                      ", \\\n";
      }
    }
    s += std::string(references.empty() ? "  unset key\n" : "  set key below\n") + "  set xtics (" +
         tics + ")\n  set xrange [0.4:" + std::to_string(members.size()) + ".6]\n  plot \\\n" +
         boxplots + points + references;
    s.erase(s.size() - 4);
    s += "\n  set xrange [*:*]\n";
  }
  s += "  unset multiplot\n";
  write("best100_boxplot.gp", wrap_png_and_svg("best100_boxplot", s, gnuplot));

  draw("training_curves");
  draw("training_runs");
  draw("best100_boxplot");
  return written;
}

}  // namespace fisherkit::analysis
