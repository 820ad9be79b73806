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

// --- the settings as axes ---------------------------------------------------------------------

struct Band {
  double median, q1, q3;
};
Band band(const std::vector<double>& v) {
  const Summary s = describe(v);
  return {s.median, s.q1, s.q3};
}
// Appends " median q1 q3" (by +=: GCC 12 warns wrongly about " " + a temporary, -Wrestrict).
void append(std::string& line, const Band& b) {
  for (double v : {b.median, b.q1, b.q3}) {
    line += ' ';
    line += format_plot_value(v);
  }
}

// Methods that ran under more than one setting read rtol and maxit; the others are one point.
std::vector<std::string> krylov_methods(const InversionData& data) {
  std::vector<std::string> out;
  for (const auto& m : data.methods())
    if (is_krylov_method(m)) out.push_back(m);
  return out;
}

// One gnuplot data block per method (index i is methods()[i]), one line per setting of the first
// damping, ordered by median operator applications: medians and quartiles over the updates.
std::string accuracy_cost_data(const InversionData& data, const std::vector<SettingInfo>& settings,
                               double damping) {
  std::map<std::pair<std::int64_t, double>, double> exact_norm;
  for (const auto& e : data.eigen) exact_norm[{e.update, e.damping}] = e.exact_step_norm;
  std::string out;
  for (const auto& method : data.methods()) {
    out += "# " + method +
           ": setting rtol maxit ops ops_q1 ops_q3 seconds seconds_q1 seconds_q3 angle angle_q1 "
           "angle_q3 ratio ratio_q1 ratio_q3\n";
    std::vector<std::pair<double, std::string>> lines;
    for (const SettingInfo& setting : settings) {
      if (setting.damping != damping) continue;
      std::vector<double> ops, seconds, angle, ratio;
      for (const auto& r : data.per_update) {
        if (r.method != method || r.setting != setting.label) continue;
        ops.push_back(positive_or_nan(r.operator_applications));
        seconds.push_back(positive_or_nan(r.seconds));
        angle.push_back(floored(r.angle_to_exact));
        const auto e =
            std::isfinite(r.damping) ? exact_norm.find({r.update, r.damping}) : exact_norm.end();
        ratio.push_back(e != exact_norm.end() && e->second > 0 ? r.step_norm / e->second
                                                               : std::nan(""));
      }
      if (angle.empty()) continue;
      const Band o = band(ops), t = band(seconds), a = band(angle), q = band(ratio);
      std::string line = setting.label + " " + format_plot_value(setting.rtol) + " " +
                         format_plot_value(setting.maxit);
      for (const Band& b : {o, t, a, q}) append(line, b);
      lines.emplace_back(std::isfinite(o.median) ? o.median : t.median, line + "\n");
    }
    std::stable_sort(lines.begin(), lines.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [key, line] : lines) out += line;
    // An empty block would end the file early for gnuplot's index; NaN rows plot nothing.
    if (lines.empty()) out += "none NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN\n";
    out += "\n\n";
  }
  return out;
}

std::string accuracy_cost_script(const InversionData& data, double damping) {
  const auto methods = data.methods();
  std::string title =
      "Accuracy against cost, one curve per method through its settings at d = " +
      format_short(damping) + " (medians over " +
      std::to_string(data.eigen.size() / std::max<std::size_t>(1, data.dampings().size())) +
      " updates, bars: IQR)";
  std::string s;
  s += "  set datafile missing NaN\n";
  s += "  set multiplot layout 2,2 title " + gnuplot_string(title + "\n") + " font \",14\"\n";
  s += "  set grid\n  set logscale x\n  set format x \"10^{%L}\"\n";
  s += "  set key outside top center horizontal samplen 2 font \",10\"\n";
  // Columns: 4-6 ops, 7-9 seconds, 10-12 angle, 13-15 ratio.
  const auto panel = [&](const std::string& panel_title, const std::string& xlabel, int xcol,
                         const std::string& ylabel, int ycol, bool log_y) {
    s += "  set title " + gnuplot_string(panel_title) + "\n";
    s += "  set xlabel " + gnuplot_string(xlabel) + "\n  set ylabel " + gnuplot_string(ylabel) +
         "\n";
    s += log_y ? "  set logscale y\n  set format y \"10^{%L}\"\n"
               : "  unset logscale y\n  set format y \"%g\"\n";
    const std::string x = std::to_string(xcol), y = std::to_string(ycol);
    const std::string using_bars = x + ":" + y + ":" + std::to_string(xcol + 1) + ":" +
                                   std::to_string(xcol + 2) + ":" + std::to_string(ycol + 1) + ":" +
                                   std::to_string(ycol + 2);
    s += "  plot \\\n";
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const std::string idx = std::to_string(i);
      s += "    'accuracy_cost.dat' index " + idx + " using " + using_bars +
           " with xyerrorbars pt 7 ps 0.6 lc rgb " + solid(i) + " notitle, \\\n";
      s += "    'accuracy_cost.dat' index " + idx + " using " + x + ":" + y +
           " with lines lw 2 lc rgb " + solid(i) + " title " + gnuplot_string(methods[i]) +
           (i + 1 < methods.size() ? ", \\\n" : "\n");
    }
  };
  const std::string angle = "angle to the exact step (rad; 0 drawn at 1e-17)";
  const std::string ratio = "||x|| / ||x*||";
  panel("(a) angle against operator applications (methods that apply F)",
        "operator applications F·v per solve", 4, angle, 10, true);
  panel("(b) angle against time", "seconds per solve", 7, angle, 10, true);
  panel("(c) step-norm ratio against operator applications", "operator applications F·v per solve",
        4, ratio, 13, false);
  panel("(d) step-norm ratio against time", "seconds per solve", 7, ratio, 13, false);
  s += "  unset multiplot\n";
  return s;
}

// One block per Krylov method, then one for the exact step: a line per damping with that
// damping's median d / λmax (and quartiles) and the method's medians and quartiles at the first
// tolerance and cap of the damping.
std::string damping_data(const InversionData& data, const std::vector<SettingInfo>& settings,
                         const std::vector<double>& dampings) {
  std::map<double, std::vector<double>> ratio, exact;
  for (const auto& e : data.eigen) {
    ratio[e.damping].push_back(e.lambda_max_exact > 0 ? e.damping / e.lambda_max_exact
                                                      : std::nan(""));
    exact[e.damping].push_back(e.exact_step_norm);
  }
  std::vector<double> sorted = dampings;
  std::sort(sorted.begin(), sorted.end());
  const auto first_of = [&](double d) -> const SettingInfo* {
    for (const SettingInfo& s : settings)
      if (s.damping == d) return &s;  // settings are ordered: the first at d has rtol[0], maxit[0]
    return nullptr;
  };
  const auto prefix = [&](double d) {
    const Band r = band(ratio[d]);
    return format_plot_value(d) + " " + format_plot_value(r.median) + " " +
           format_plot_value(r.q1) + " " + format_plot_value(r.q3);
  };
  std::string out;
  for (const auto& method : krylov_methods(data)) {
    out += "# " + method +
           ": d ratio ratio_q1 ratio_q3 angle angle_q1 angle_q3 iterations iterations_q1 "
           "iterations_q3 norm norm_q1 norm_q3\n";
    for (double d : sorted) {
      const SettingInfo* setting = first_of(d);
      std::vector<double> angle, iterations, norm;
      for (const auto& r : data.per_update) {
        if (r.method != method || setting == nullptr || r.setting != setting->label) continue;
        angle.push_back(floored(r.angle_to_exact));
        iterations.push_back(r.iterations);
        norm.push_back(r.step_norm);
      }
      std::string line = prefix(d);
      for (const Band& b : {band(angle), band(iterations), band(norm)}) append(line, b);
      out += line + "\n";
    }
    out += "\n\n";
  }
  out += "# exact step: d ratio ratio_q1 ratio_q3 NaN NaN NaN NaN NaN NaN norm norm_q1 norm_q3\n";
  for (double d : sorted) {
    const Band n = band(exact[d]);
    out += prefix(d) + " NaN NaN NaN NaN NaN NaN " + format_plot_value(n.median) + " " +
           format_plot_value(n.q1) + " " + format_plot_value(n.q3) + "\n";
  }
  return out;
}

std::string damping_script(const InversionData& data) {
  const auto methods = krylov_methods(data);
  const auto all = data.methods();
  const auto colour = [&](const std::string& m) {
    return solid(static_cast<std::size_t>(std::find(all.begin(), all.end(), m) - all.begin()));
  };
  const auto settings = data.settings();
  std::string krylov = "the first tolerance and cap";
  if (!settings.empty() && std::isfinite(settings.front().rtol)) {
    krylov = "rtol " + format_short(settings.front().rtol) + ", maxit " +
             format_short(settings.front().maxit);
  }
  std::string s;
  s += "  set datafile missing NaN\n";
  s += "  set multiplot layout 1,3 title " +
       gnuplot_string("The Krylov methods against the damping (" + krylov +
                      "; medians over the updates, bars: IQR; x: each damping's median d / "
                      "λ_{max})\n") +
       " font \",14\"\n";
  s += "  set grid\n  set logscale x\n  set format x \"10^{%L}\"\n  set xlabel \"d / "
       "λ_{max}\"\n";
  s += "  set key outside top center horizontal samplen 2 font \",10\"\n";
  // Columns: 2 ratio, 5-7 angle, 8-10 iterations, 11-13 norm.
  const auto panel = [&](const std::string& title, const std::string& ylabel, int ycol, bool log_y,
                         bool with_exact) {
    s += "  set title " + gnuplot_string(title) + "\n  set ylabel " + gnuplot_string(ylabel) + "\n";
    s += log_y ? "  set logscale y\n  set format y \"10^{%L}\"\n"
               : "  unset logscale y\n  set format y \"%g\"\n";
    const std::string y = std::to_string(ycol);
    const std::string bars =
        "2:" + y + ":" + std::to_string(ycol + 1) + ":" + std::to_string(ycol + 2);
    s += "  plot \\\n";
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const std::string idx = std::to_string(i);
      s += "    'damping.dat' index " + idx + " using " + bars +
           " with yerrorbars pt 7 ps 0.6 lc rgb " + colour(methods[i]) + " notitle, \\\n";
      s += "    'damping.dat' index " + idx + " using 2:" + y + " with lines lw 2 lc rgb " +
           colour(methods[i]) + " title " + gnuplot_string(methods[i]) + ", \\\n";
    }
    if (with_exact) {
      const std::string idx = std::to_string(methods.size());
      s += "    'damping.dat' index " + idx + " using 2:" + y +
           " with linespoints lw 2 dt 2 pt 6 lc rgb \"black\" title \"exact ||x*||\", \\\n";
    }
    s.erase(s.size() - 4);
    s += "\n";
  };
  panel("(a) angle to the exact step", "angle (rad; 0 drawn at 1e-17)", 5, true, false);
  panel("(b) iterations", "iterations", 8, false, false);
  panel("(c) step norm", "||x||", 11, true, true);
  s += "  unset multiplot\n";
  return s;
}

}  // namespace

std::vector<std::filesystem::path> draw_inversion_figures(const InversionData& all,
                                                          const std::filesystem::path& out_dir,
                                                          const GnuplotOptions& gnuplot,
                                                          std::size_t window) {
  // The figures against the update show the first setting and its damping (the agent's).
  const auto settings = all.settings();
  const auto dampings = all.dampings();
  InversionData data;
  data.folder = all.folder;
  data.run = all.run;
  data.has_cross_check = all.has_cross_check;
  const std::string first_setting = settings.empty() ? std::string("s0") : settings.front().label;
  for (const auto& r : all.per_update)
    if (r.setting == first_setting) data.per_update.push_back(r);
  for (const auto& r : all.eigen)
    if (!dampings.empty() && r.damping == dampings.front()) data.eigen.push_back(r);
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
  if (settings.size() > 1) {
    write("accuracy_cost.dat", accuracy_cost_data(all, settings, dampings.front()));
    write("accuracy_cost.gp",
          wrap_png_and_svg("accuracy_cost", accuracy_cost_script(all, dampings.front()), gnuplot));
    run_gnuplot(out_dir / "accuracy_cost.gp", gnuplot.executable);
    written.push_back(out_dir / "accuracy_cost.png");
    written.push_back(out_dir / "accuracy_cost.svg");
  }
  if (dampings.size() > 1) {
    write("damping.dat", damping_data(all, settings, dampings));
    write("damping.gp", wrap_png_and_svg("damping", damping_script(all), gnuplot));
    run_gnuplot(out_dir / "damping.gp", gnuplot.executable);
    written.push_back(out_dir / "damping.png");
    written.push_back(out_dir / "damping.svg");
  }
  return written;
}

}  // namespace fisherkit::analysis
