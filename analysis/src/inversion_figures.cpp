#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/output.hpp"
#include "fisherkit/analysis/statistics.hpp"
#include "plot_style.hpp"

namespace fisherkit::analysis {
namespace {

using detail::faint;

using detail::solid;

// Log axes cannot show 0; an exact method can agree with the reference to the last bit.
constexpr double kLogFloor = 1e-17;

double floored(double v) {
  return std::isfinite(v) ? std::max(v, kLogFloor) : v;
}
double positive_or_nan(double v) {
  return v > 0.0 ? v : std::nan("");
}

// A table of columns aligned on the sorted list of updates, written with a header line that the
// gnuplot scripts address by name.
class Table {
 public:
  explicit Table(std::vector<std::int64_t> updates) : updates_(std::move(updates)) {
    for (std::size_t i = 0; i < updates_.size(); ++i) index_[updates_[i]] = i;
  }
  // Adds `name` (values at `at`) and `name_ma`, the moving average over the series' own points.
  void add(const std::string& name, const std::vector<std::int64_t>& at,
           const std::vector<double>& values, std::size_t window, bool with_average = true) {
    std::vector<std::pair<std::int64_t, double>> points;
    for (std::size_t i = 0; i < at.size(); ++i) points.emplace_back(at[i], values[i]);
    std::stable_sort(points.begin(), points.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<double> ordered;
    for (const auto& p : points) ordered.push_back(p.second);
    put(name, points, ordered);
    if (with_average) put(name + "_ma", points, moving_average(ordered, window));
  }
  std::string text() const {
    std::string out = "update";
    for (const auto& n : names_) {
      out += ' ';
      out += n;
    }
    out += "\n";
    for (std::size_t r = 0; r < updates_.size(); ++r) {
      out += std::to_string(updates_[r]);
      for (const auto& c : columns_) {
        out += ' ';
        out += format_plot_value(c[r]);
      }
      out += "\n";
    }
    return out;
  }

 private:
  void put(const std::string& name, const std::vector<std::pair<std::int64_t, double>>& points,
           const std::vector<double>& values) {
    std::vector<double> column(updates_.size(), std::nan(""));
    for (std::size_t i = 0; i < points.size(); ++i) column[index_.at(points[i].first)] = values[i];
    names_.push_back(name);
    columns_.push_back(std::move(column));
  }
  std::vector<std::int64_t> updates_;
  std::map<std::int64_t, std::size_t> index_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

std::string figure_title(const InversionData& data) {
  std::string title = "Inversion study";
  const auto& run = data.run;
  if (run.is_object()) {
    if (run.contains("env") && run["env"].is_string())
      title += ": " + run["env"].get<std::string>();
    if (run.contains("stepper") && run["stepper"].is_string()) {
      title += ", stepping with " + run["stepper"].get<std::string>();
    }
  }
  return title + " (" + std::to_string(data.eigen.size()) + " updates)";
}

// A band of the paper's Figure 3, shaded under a panel's curves.
struct Shade {
  Band band;
  std::string colour;  // "#AARRGGBB"
  std::string title;
};

std::string shade_plot(const std::vector<Shade>& shades) {
  std::string plot;
  for (const Shade& b : shades) {
    // The bands are figures read off a plot: four significant digits say all of them.
    plot += "    'inversion.dat' using \"update\":(" + format_short(b.band.low) + "):(" +
            format_short(b.band.high) + ") with filledcurves fc rgb " + b.colour +
            " fs solid noborder title " + gnuplot_string(b.title) + ", \\\n";
  }
  return plot;
}

std::string inversion_script(const InversionData& data, const std::vector<std::string>& methods,
                             std::size_t window) {
  const std::string ma = std::to_string(window) + "-update moving average";
  // A paper-regime run is drawn against the paper's Figure 3: its bands shaded on the panels,
  // and the norm ratio and d / λmax, which the paper reports as ranges, as two more panels.
  const bool paper = is_paper_regime(data);
  const PaperFigure3& fig3 = kPaperFigure3;
  const auto index_of = [&](const std::string& method) {
    return static_cast<std::size_t>(std::find(methods.begin(), methods.end(), method) -
                                    methods.begin());
  };
  const std::string grey = "\"#d8000000\"";
  const auto shades = [&](std::vector<Shade> bands) {
    return paper ? bands : std::vector<Shade>{};
  };
  std::string s;
  s += "  set datafile columnheaders\n";
  s += "  set datafile missing NaN\n";
  s += std::string("  set multiplot layout ") + (paper ? "3,2" : "2,2") + " title " +
       gnuplot_string(figure_title(data) + "; dots: raw, lines: " + ma +
                      (paper ? "; shaded: the paper's Figure 3" : "") + "\n") +
       " font \",14\"\n";
  s += "  set grid\n  set xlabel \"update\"\n  set key outside top center horizontal samplen 2 "
       "font \",10\"\n  set autoscale xfix\n";
  const auto panel = [&](const std::string& title, const std::string& ylabel, bool log,
                         const std::string& suffix, bool with_exact,
                         const std::vector<Shade>& bands) {
    s += "  set title " + gnuplot_string(title) + "\n";
    s += "  set ylabel " + gnuplot_string(ylabel) + "\n";
    s += log ? "  set logscale y\n  set format y \"10^{%L}\"\n"
             : "  unset logscale y\n  set format y \"%g\"\n";
    std::string plot = "  plot \\\n" + shade_plot(bands);
    std::string lines;
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const std::string col = methods[i] + "_" + suffix;
      plot += "    'inversion.dat' using \"update\":\"" + col +
              "\" with points pt 7 ps 0.25 lc rgb " + faint(i) + " notitle, \\\n";
      lines += "    'inversion.dat' using \"update\":\"" + col + "_ma\" with lines lw 2 lc rgb " +
               solid(i) + " title " + gnuplot_string(methods[i]) + ", \\\n";
    }
    if (with_exact) {
      plot +=
          "    'inversion.dat' using \"update\":\"exact_step_norm\" with points pt 7 ps 0.25 lc "
          "rgb \"#b0000000\" notitle, \\\n";
      lines +=
          "    'inversion.dat' using \"update\":\"exact_step_norm_ma\" with lines lw 2 dt 2 lc "
          "rgb \"black\" title \"exact (reference)\", \\\n";
    }
    s += plot + lines;
    s.erase(s.size() - 4);  // the last ", \\\n"
    s += "\n";
  };
  panel("(a) step norm ||x||", "||x||", false, "step_norm", true,
        shades({{fig3.krylov_step_norm, faint(index_of("cg"), "c8"), "paper: Krylov"},
                {fig3.exact_step_norm, grey, "paper: true inverse"}}));
  panel("(b) angle between each step and the exact step", "angle (rad; 0 drawn at 1e-17)", true,
        "angle", false, shades({{fig3.angle, grey, "paper: CG, MINRES-QLP"}}));
  panel(
      "(c) time per solve", "seconds", true, "seconds", false,
      shades({{fig3.cg_seconds, faint(index_of("cg"), "c8"), "paper: LinCG"},
              {fig3.minres_qlp_seconds, faint(index_of("minres-qlp"), "c8"), "paper: MinresQLP"},
              {fig3.exact_seconds, faint(index_of("gauss-jordan"), "c8"), "paper: true inverse"}}));
  s += "  set title \"(d) largest eigenvalue of F and the damping\"\n";
  s += "  set ylabel \"value\"\n  unset logscale y\n  set format y \"%g\"\n";
  s +=
      "  plot \\\n" + shade_plot(shades({{fig3.lambda_max, grey, "paper: λ_{max}"}})) +
      "    'inversion.dat' using \"update\":\"lambda_max_exact\" with points pt 7 ps 0.25 lc rgb "
      "\"#b0000000\" notitle, \\\n"
      "    'inversion.dat' using \"update\":\"lambda_max_paper\" with points pt 7 ps 0.25 lc rgb " +
      faint(3) +
      " notitle, \\\n"
      "    'inversion.dat' using \"update\":\"lambda_max_exact_ma\" with lines lw 2 lc rgb "
      "\"black\" title \"λ_{max} (exact)\", \\\n"
      "    'inversion.dat' using \"update\":\"lambda_max_paper_ma\" with lines lw 2 lc rgb " +
      solid(3) +
      " title \"λ_{max} (paper, App. C)\", \\\n"
      "    'inversion.dat' using \"update\":\"damping\" with lines lw 2 lc rgb " +
      solid(0) + " title \"damping d\"\n";
  if (paper) {
    std::vector<std::string> krylov;
    for (const std::string m : {"cg", "minres-qlp"})
      if (index_of(m) < methods.size()) krylov.push_back(m);
    s += "  set title \"(e) step norm over the exact step's, ||x|| / ||x*||\"\n";
    s += "  set ylabel \"ratio\"\n";
    s += "  plot \\\n" +
         shade_plot({{fig3.step_norm_ratio, grey, "paper: 10-15 % shorter (not reproduced)"}});
    std::string lines;
    for (const std::string& m : krylov) {
      const std::size_t i = index_of(m);
      s += "    'inversion.dat' using \"update\":\"" + m +
           "_norm_ratio\" with points pt 7 ps 0.25 lc rgb " + faint(i) + " notitle, \\\n";
      lines += "    'inversion.dat' using \"update\":\"" + m +
               "_norm_ratio_ma\" with lines lw 2 lc rgb " + solid(i) + " title " +
               gnuplot_string(m) + ", \\\n";
    }
    s += lines;
    s.erase(s.size() - 4);
    s += "\n";
    s += "  set title \"(f) damping over the largest eigenvalue, d / λ_{max}\"\n";
    s += "  set ylabel \"d / λ_{max}\"\n";
    s += "  plot \\\n" + shade_plot({{fig3.damping_over_lambda_max, grey, "paper: 5-10 %"}}) +
         "    'inversion.dat' using \"update\":\"damping_over_lambda_max\" with points pt 7 ps "
         "0.25 lc rgb \"#b0000000\" notitle, \\\n"
         "    'inversion.dat' using \"update\":\"damping_over_lambda_max_ma\" with lines lw 2 lc "
         "rgb \"black\" title \"d / λ_{max}\"\n";
  }
  s += "  unset multiplot\n";
  return s;
}

std::string estimator_script(std::size_t updates) {
  const std::vector<std::pair<std::string, std::string>> estimators = {
      {"power", "power iteration"}, {"lanczos", "Lanczos"}, {"paper", "paper (App. C ascent)"}};
  std::string s;
  s += "  set datafile columnheaders\n  set datafile missing NaN\n";
  s += "  set multiplot layout 1,2 title " +
       gnuplot_string("λ_{max} estimators against the exact eigenvalue (" +
                      std::to_string(updates) + " updates)\n") +
       " font \",14\"\n";
  s += "  set grid\n  set xlabel \"update\"\n  set logscale y\n  set format y \"10^{%L}\"\n";
  s += "  set key outside top center horizontal samplen 2 font \",10\"\n  set autoscale xfix\n";
  s += "  set title \"(a) relative error |estimate - exact| / exact\"\n";
  s += "  set ylabel \"relative error (0 drawn at 1e-17)\"\n";
  s += "  plot \\\n";
  for (std::size_t i = 0; i < estimators.size(); ++i) {
    s += "    'lambda_max_estimators.dat' using \"update\":\"" + estimators[i].first +
         "_relative_error\" with points pt 7 ps 0.4 lc rgb " + solid(i) + " title " +
         gnuplot_string(estimators[i].second) + ", \\\n";
  }
  s += "    1e-2 with lines dt 2 lw 2 lc rgb \"black\" title \"1 %\"\n";
  s += "  set title \"(b) operator applications per estimate\"\n";
  s += "  set ylabel \"F·v products\"\n";
  s += "  plot \\\n";
  for (std::size_t i = 0; i < estimators.size(); ++i) {
    s += "    'lambda_max_estimators.dat' using \"update\":\"" + estimators[i].first +
         "_operator_applications\" with points pt 7 ps 0.4 lc rgb " + solid(i) + " title " +
         gnuplot_string(estimators[i].second) + (i + 1 < estimators.size() ? ", \\\n" : "\n");
  }
  s += "  unset multiplot\n";
  return s;
}

}  // namespace

std::vector<std::filesystem::path> draw_inversion_figures(const InversionData& data,
                                                          const std::filesystem::path& out_dir,
                                                          const GnuplotOptions& gnuplot,
                                                          std::size_t window) {
  const auto methods = data.methods();
  std::set<std::int64_t> update_set;
  for (const auto& r : data.per_update) update_set.insert(r.update);
  for (const auto& r : data.eigen) update_set.insert(r.update);
  Table table(std::vector<std::int64_t>(update_set.begin(), update_set.end()));
  const bool paper = is_paper_regime(data);
  std::map<std::int64_t, double> exact_by_update;
  for (const auto& r : data.eigen) exact_by_update[r.update] = r.exact_step_norm;
  for (const auto& method : methods) {
    std::vector<std::int64_t> at;
    std::vector<double> norm, angle, seconds, ratio;
    for (const auto& r : data.per_update) {
      if (r.method != method) continue;
      at.push_back(r.update);
      norm.push_back(r.step_norm);
      angle.push_back(floored(r.angle_to_exact));
      seconds.push_back(positive_or_nan(r.seconds));
      const auto e = exact_by_update.find(r.update);
      ratio.push_back(e != exact_by_update.end() && e->second > 0.0 ? r.step_norm / e->second
                                                                    : std::nan(""));
    }
    table.add(method + "_step_norm", at, norm, window);
    table.add(method + "_angle", at, angle, window);
    table.add(method + "_seconds", at, seconds, window);
    if (paper) table.add(method + "_norm_ratio", at, ratio, window);
  }
  std::vector<std::int64_t> at;
  std::vector<double> exact_norm, damping, lambda_exact, lambda_paper, damping_ratio;
  std::vector<double> power_error, lanczos_error, paper_error, power_ops, lanczos_ops, paper_ops;
  const auto error = [](double estimate, double exact) {
    return exact != 0.0 ? floored(std::fabs(estimate - exact) / std::fabs(exact)) : std::nan("");
  };
  for (const auto& r : data.eigen) {
    at.push_back(r.update);
    exact_norm.push_back(r.exact_step_norm);
    damping.push_back(r.damping);
    lambda_exact.push_back(r.lambda_max_exact);
    lambda_paper.push_back(r.lambda_max_paper);
    damping_ratio.push_back(r.lambda_max_exact > 0.0 ? r.damping / r.lambda_max_exact
                                                     : std::nan(""));
    power_error.push_back(error(r.lambda_max_power, r.lambda_max_exact));
    lanczos_error.push_back(error(r.lambda_max_lanczos, r.lambda_max_exact));
    paper_error.push_back(error(r.lambda_max_paper, r.lambda_max_exact));
    power_ops.push_back(positive_or_nan(r.power_operator_applications));
    lanczos_ops.push_back(positive_or_nan(r.lanczos_operator_applications));
    paper_ops.push_back(positive_or_nan(r.paper_operator_applications));
  }
  table.add("exact_step_norm", at, exact_norm, window);
  table.add("damping", at, damping, window, false);
  table.add("lambda_max_exact", at, lambda_exact, window);
  table.add("lambda_max_paper", at, lambda_paper, window);
  if (paper) table.add("damping_over_lambda_max", at, damping_ratio, window);

  Table estimators(at.empty() ? std::vector<std::int64_t>{} : [&] {
    std::vector<std::int64_t> sorted = at;
    std::sort(sorted.begin(), sorted.end());
    return sorted;
  }());
  estimators.add("power_relative_error", at, power_error, window, false);
  estimators.add("lanczos_relative_error", at, lanczos_error, window, false);
  estimators.add("paper_relative_error", at, paper_error, window, false);
  estimators.add("power_operator_applications", at, power_ops, window, false);
  estimators.add("lanczos_operator_applications", at, lanczos_ops, window, false);
  estimators.add("paper_operator_applications", at, paper_ops, window, false);

  std::vector<std::filesystem::path> written;
  const auto write = [&](const std::string& name, const std::string& content) {
    write_text_file(out_dir / name, content);
    written.push_back(out_dir / name);
  };
  write("inversion.dat", table.text());
  GnuplotOptions inversion_size = gnuplot;
  if (paper) inversion_size.height = gnuplot.height * 3 / 2;  // a third row of panels
  write("inversion.gp",
        wrap_png_and_svg("inversion", inversion_script(data, methods, window), inversion_size));
  write("lambda_max_estimators.dat", estimators.text());
  write("lambda_max_estimators.gp",
        wrap_png_and_svg("lambda_max_estimators", estimator_script(data.eigen.size()), gnuplot));
  run_gnuplot(out_dir / "inversion.gp", gnuplot.executable);
  written.push_back(out_dir / "inversion.png");
  written.push_back(out_dir / "inversion.svg");
  run_gnuplot(out_dir / "lambda_max_estimators.gp", gnuplot.executable);
  written.push_back(out_dir / "lambda_max_estimators.png");
  written.push_back(out_dir / "lambda_max_estimators.svg");
  return written;
}

}  // namespace fisherkit::analysis
