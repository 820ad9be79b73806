#pragma once
// Reader for the golden trajectories in $FISHERKIT_SHARED_DIR/golden/envs (format in that
// folder's README): manifest.csv lists the cases, each case file is one trajectory.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fisherkit::envs::testing {

inline std::string golden_dir() {
  return std::string(FISHERKIT_SHARED_DIR) + "/golden/envs";
}

/// Splits one CSV line, honouring double quotes (the manifest's notes contain commas).
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"') {
      if (quoted && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else {
        quoted = !quoted;
      }
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

inline std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) rows.push_back(split_csv_line(line));
  }
  return rows;
}

inline std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline double to_double(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw std::runtime_error("not a number: '" + s + "'");
  return v;
}

/// One manifest row.
struct GoldenCase {
  std::string env;                     // "cartpole" or "acrobot"
  std::string name;                    // e.g. cp08_theta_exactly_thr
  std::string file;                    // relative to golden_dir()
  std::vector<std::string> init_text;  // init_0..init_3 exactly as written (%.17g)
  std::vector<double> init;
  int planned_steps = 0, steps = 0;
  bool terminated = false;
  std::string end_reason;
  double ret = 0;
  int open_loop_horizon = 0;
  bool end_robust = false;

  /// The Gym id whose time limit the file's `truncated` column follows (the v1 limit, 500).
  std::string gym_id() const { return env == "cartpole" ? "CartPole-v1" : "Acrobot-v1"; }
};

/// The manifest's cases for one environment ("cartpole" or "acrobot"); empty if it is unreadable
/// (the ManifestListsCases tests then fail).
inline std::vector<GoldenCase> load_manifest(const std::string& env) {
  std::vector<GoldenCase> cases;
  std::vector<std::vector<std::string>> rows;
  try {
    rows = read_csv(golden_dir() + "/manifest.csv");
  } catch (const std::exception&) {
    return cases;
  }
  if (rows.empty()) return cases;
  const std::vector<std::string>& header = rows[0];
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    throw std::runtime_error("manifest.csv has no column " + name);
  };
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    if (row.at(col("env")) != env) continue;
    GoldenCase c;
    c.env = env;
    c.name = row.at(col("case"));
    c.file = row.at(col("file"));
    for (int i = 0; i < 4; ++i) {
      c.init_text.push_back(row.at(col("init_" + std::to_string(i))));
      c.init.push_back(to_double(c.init_text.back()));
    }
    c.planned_steps = std::stoi(row.at(col("planned_steps")));
    c.steps = std::stoi(row.at(col("steps")));
    c.terminated = row.at(col("terminated")) == "1";
    c.end_reason = row.at(col("end_reason"));
    c.ret = to_double(row.at(col("return")));
    c.open_loop_horizon = std::stoi(row.at(col("open_loop_horizon")));
    c.end_robust = row.at(col("end_robust")) == "1";
    cases.push_back(c);
  }
  return cases;
}

inline void PrintTo(const GoldenCase& c, std::ostream* os) {
  *os << c.name;
}

/// One trajectory row (the state after `step` calls to step()).
struct GoldenRow {
  int step = 0;
  int action = -1;
  std::vector<double> obs;  // before the float32 cast
  double reward = 0;
  bool terminated = false, truncated = false;
  std::vector<double> state;
  std::vector<float> obs32;
};

inline std::vector<GoldenRow> load_trajectory(const GoldenCase& c) {
  const auto rows = read_csv(golden_dir() + "/" + c.file);
  if (rows.size() < 2) throw std::runtime_error(c.file + ": no data rows");
  const auto& header = rows[0];
  std::size_t n_obs = 0, n_state = 0;
  for (const auto& h : header) {
    if (h.rfind("obs_", 0) == 0) ++n_obs;
    if (h.rfind("state_", 0) == 0) ++n_state;
  }
  std::vector<GoldenRow> out;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& f = rows[r];
    if (f.size() != 5 + 2 * n_obs + n_state) throw std::runtime_error(c.file + ": bad row");
    GoldenRow row;
    std::size_t i = 0;
    row.step = std::stoi(f[i++]);
    row.action = std::stoi(f[i++]);
    for (std::size_t k = 0; k < n_obs; ++k) row.obs.push_back(to_double(f[i++]));
    row.reward = to_double(f[i++]);
    row.terminated = f[i++] == "1";
    row.truncated = f[i++] == "1";
    for (std::size_t k = 0; k < n_state; ++k) row.state.push_back(to_double(f[i++]));
    for (std::size_t k = 0; k < n_obs; ++k)
      row.obs32.push_back(std::strtof(f[i++].c_str(), nullptr));
    out.push_back(row);
  }
  return out;
}

/// |got - ref| <= tol * max(1, |ref|), the golden README's one-step criterion.
inline bool close_relative(double got, double ref, double tol) {
  const double scale = std::abs(ref) > 1 ? std::abs(ref) : 1.0;
  return std::abs(got - ref) <= tol * scale;
}

}  // namespace fisherkit::envs::testing
