#pragma once
// A progress reporter for long runs: a one-line bar redrawn in place when the stream is a
// terminal, one plain line every few seconds otherwise (logs, pipes, CI).

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace fisherkit::agent {

struct ProgressOptions {
  std::string label = "progress";       ///< printed first, e.g. "train" or "inversion"
  std::string unit = "ep";              ///< rate unit: "<unit>/s"
  double plain_interval_seconds = 5.0;  ///< plain mode: at most one line this often
  double bar_interval_seconds = 0.1;    ///< terminal mode: redraw at most this often
  int bar_width = 24;
  /// -1: detect with isatty on the stream; 0: plain lines; 1: terminal bar.
  int terminal = -1;
};

class ProgressReporter {
 public:
  /// total ≥ 1 items; reports go to `stream` (stderr by default).
  explicit ProgressReporter(std::int64_t total, ProgressOptions options = {},
                            std::FILE* stream = stderr);
  /// `done` items finished so far (starting count for resumed work may be > 0: the rate counts
  /// only items done since construction); `status` is free text such as "return 200 best100 195".
  void update(std::int64_t done, const std::string& status);
  /// Prints the final state and, in terminal mode, ends the line.
  void finish(const std::string& status);
  bool terminal() const { return terminal_; }

 private:
  void print(bool final_line);
  double elapsed() const;

  std::int64_t total_;
  ProgressOptions o_;
  std::FILE* stream_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  double last_print_ = -1e300;
  std::int64_t first_done_ = -1;
  std::int64_t done_ = 0;
  std::string status_;
};

/// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace fisherkit::agent
