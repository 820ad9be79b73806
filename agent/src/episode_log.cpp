#include "fisherkit/agent/episode_log.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include <unistd.h>

namespace fisherkit::agent {

const char* episodes_csv_header() {
  static const std::string header = [] {
    std::string h;
    for_each_episode_field([&h](const auto& field) {
      if (!field.csv) return;
      if (!h.empty()) h += ',';
      h += field.name;
    });
    return h;
  }();
  return header.c_str();
}

std::string to_csv_line(const EpisodeRecord& r) {
  std::string line;
  bool first = true;
  for_each_episode_field([&](const auto& field) {
    if (!field.csv) return;
    using T = typename std::decay_t<decltype(field)>::type;
    const T v = r.*field.member;
    char buf[64];
    if constexpr (std::is_same_v<T, double>)
      std::snprintf(buf, sizeof buf, "%.17g", v);
    else if constexpr (std::is_same_v<T, int>)
      std::snprintf(buf, sizeof buf, "%d", v);
    else
      std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    if (!first) line += ',';
    first = false;
    line += buf;
  });
  return line;
}

std::optional<double> best_window_average(const std::vector<double>& returns, std::size_t window) {
  BestWindowAverage b(window);
  for (double r : returns) b.push(r);
  return b.best();
}

BestWindowAverage::BestWindowAverage(std::size_t window) : window_(window) {
  if (window < 1) throw std::invalid_argument("BestWindowAverage: window must be >= 1");
}

void BestWindowAverage::push(double ret) {
  returns_.push_back(ret);
  sum_ += ret;
  if (returns_.size() > window_) sum_ -= returns_[returns_.size() - 1 - window_];
  if (returns_.size() >= window_) {
    // Re-summing the window every 100 pushes keeps the running sum's rounding from drifting.
    if (returns_.size() % window_ == 0) {
      sum_ = 0;
      for (std::size_t i = returns_.size() - window_; i < returns_.size(); ++i) sum_ += returns_[i];
    }
    const double mean = sum_ / static_cast<double>(window_);
    if (!best_ || mean > *best_) best_ = mean;
  }
}

EpisodeCsvWriter::EpisodeCsvWriter(const std::string& path,
                                   const std::vector<EpisodeRecord>& existing)
    : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  std::fprintf(f_, "%s\n", episodes_csv_header());
  for (const auto& r : existing) std::fprintf(f_, "%s\n", to_csv_line(r).c_str());
  std::fflush(f_);
  fsync(fileno(f_));
}

EpisodeCsvWriter::~EpisodeCsvWriter() {
  if (f_) std::fclose(f_);
}

void EpisodeCsvWriter::append(const EpisodeRecord& r) {
  if (std::fprintf(f_, "%s\n", to_csv_line(r).c_str()) < 0 || std::fflush(f_) != 0)
    throw std::runtime_error("cannot append to " + path_ + ": " + std::strerror(errno));
}

}  // namespace fisherkit::agent
