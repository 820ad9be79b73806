#pragma once
// One row of episodes.csv, the best-100 rule of Gym's leaderboard, and the CSV writer.

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace fisherkit::agent {

/// What one finished episode reports. Iterations and solve time are means over the episode's
/// updates (0 when it had none). epsilon, learning_rate and damping are the values after the
/// episode's last step (what the next step would use).
struct EpisodeRecord {
  std::int64_t episode = 0;  ///< 0-based index
  int steps = 0;
  double ret = 0;  ///< undiscounted return
  double epsilon = 0;
  double learning_rate = 0;
  double damping = 0;
  double solver_iterations = 0;
  double solve_seconds = 0;
  double wall_seconds = 0;   ///< since the run started (resumed runs include earlier sessions)
  std::int64_t updates = 0;  ///< updates made during the episode (not a CSV column)
};

/// One field of EpisodeRecord, as the field table below lists it.
template <class T>
struct EpisodeField {
  using type = T;
  const char* name;  ///< its episodes.csv column (also the name in messages)
  T EpisodeRecord::*member;
  bool csv;     ///< a column of episodes.csv (updates is not)
  bool timing;  ///< a wall-clock measurement: the one thing two runs of a seed do not share
};

/// The fields of EpisodeRecord in their one order: every writer of a record reads this table —
/// episodes.csv's header and rows (int fields %d / %lld, doubles %.17g) and the checkpoint's
/// records (the raw values, native-endian, in this order).
inline constexpr auto episode_record_fields = std::tuple{
    EpisodeField<std::int64_t>{"episode", &EpisodeRecord::episode, true, false},
    EpisodeField<int>{"steps", &EpisodeRecord::steps, true, false},
    EpisodeField<double>{"return", &EpisodeRecord::ret, true, false},
    EpisodeField<double>{"epsilon", &EpisodeRecord::epsilon, true, false},
    EpisodeField<double>{"learning_rate", &EpisodeRecord::learning_rate, true, false},
    EpisodeField<double>{"damping", &EpisodeRecord::damping, true, false},
    EpisodeField<double>{"solver_iterations", &EpisodeRecord::solver_iterations, true, false},
    EpisodeField<double>{"solve_seconds", &EpisodeRecord::solve_seconds, true, true},
    EpisodeField<double>{"wall_seconds", &EpisodeRecord::wall_seconds, true, true},
    EpisodeField<std::int64_t>{"updates", &EpisodeRecord::updates, false, false},
};

/// Calls f(field) for every field of the table, in order.
template <class F>
constexpr void for_each_episode_field(F&& f) {
  std::apply([&f](const auto&... field) { (f(field), ...); }, episode_record_fields);
}

/// The header line of episodes.csv (no newline).
const char* episodes_csv_header();
/// One CSV line (no newline), doubles with %.17g.
std::string to_csv_line(const EpisodeRecord& r);

/// The largest mean over every complete window of `window` consecutive returns, the last window
/// included (Gym's rule; baselines' calc_avg.py drops the last window, this does not). nullopt when
/// there are fewer than `window` returns.
std::optional<double> best_window_average(const std::vector<double>& returns,
                                          std::size_t window = 100);

/// The same, kept incrementally as returns arrive.
class BestWindowAverage {
 public:
  explicit BestWindowAverage(std::size_t window = 100);
  void push(double ret);
  std::optional<double> best() const { return best_; }
  std::size_t count() const { return returns_.size(); }

 private:
  std::size_t window_;
  std::vector<double> returns_;
  double sum_ = 0;
  std::optional<double> best_;
};

/// Appends rows to episodes.csv and flushes each one, so a killed run keeps every finished episode.
class EpisodeCsvWriter {
 public:
  /// Creates (truncates) the file and writes the header, then writes `existing` rows (for resume).
  EpisodeCsvWriter(const std::string& path, const std::vector<EpisodeRecord>& existing = {});
  ~EpisodeCsvWriter();
  EpisodeCsvWriter(const EpisodeCsvWriter&) = delete;
  EpisodeCsvWriter& operator=(const EpisodeCsvWriter&) = delete;
  void append(const EpisodeRecord& r);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

}  // namespace fisherkit::agent
