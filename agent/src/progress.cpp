#include "fisherkit/agent/progress.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <unistd.h>

namespace fisherkit::agent {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long long>(seconds + 0.5);
  char buf[64];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", s);
  return buf;
}

ProgressReporter::ProgressReporter(std::int64_t total, ProgressOptions options, std::FILE* stream)
    : total_(total),
      o_(std::move(options)),
      stream_(stream),
      start_(std::chrono::steady_clock::now()) {
  if (total < 1) throw std::invalid_argument("ProgressReporter: total must be >= 1");
  terminal_ = o_.terminal < 0 ? isatty(fileno(stream_)) != 0 : o_.terminal == 1;
}

double ProgressReporter::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressReporter::update(std::int64_t done, const std::string& status) {
  if (first_done_ < 0) first_done_ = std::min(done, done_);
  done_ = done;
  status_ = status;
  const double now = elapsed();
  const double interval = terminal_ ? o_.bar_interval_seconds : o_.plain_interval_seconds;
  if (now - last_print_ >= interval) {
    last_print_ = now;
    print(false);
  }
}

void ProgressReporter::finish(const std::string& status) {
  status_ = status;
  print(true);
}

void ProgressReporter::print(bool final_line) {
  const double t = elapsed();
  const double since = static_cast<double>(done_ - std::max<std::int64_t>(first_done_, 0));
  const double rate = t > 0 ? since / t : 0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : NAN;
  char rate_text[64];
  std::snprintf(rate_text, sizeof rate_text, "%.2f %s/s", rate, o_.unit.c_str());
  const double fraction =
      std::clamp(static_cast<double>(done_) / static_cast<double>(total_), 0.0, 1.0);
  if (terminal_) {
    const int filled = static_cast<int>(fraction * o_.bar_width);
    std::string bar(filled, '#');
    bar.resize(o_.bar_width, '.');
    std::fprintf(stream_, "\r\033[K%s [%s] %lld/%lld %s | %s | elapsed %s eta %s", o_.label.c_str(),
                 bar.c_str(), static_cast<long long>(done_), static_cast<long long>(total_),
                 status_.c_str(), rate_text, format_duration(t).c_str(),
                 final_line ? "0s" : format_duration(eta).c_str());
    if (final_line) std::fputc('\n', stream_);
  } else {
    std::fprintf(stream_, "%s %lld/%lld (%.0f%%) %s | %s | elapsed %s eta %s\n", o_.label.c_str(),
                 static_cast<long long>(done_), static_cast<long long>(total_), 100 * fraction,
                 status_.c_str(), rate_text, format_duration(t).c_str(),
                 final_line ? "0s" : format_duration(eta).c_str());
  }
  std::fflush(stream_);
}

}  // namespace fisherkit::agent
