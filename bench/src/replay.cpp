#include "fisherkit/bench/replay.hpp"

#include <fisherkit/fisher/fisher_log.hpp>

#include <stdexcept>

namespace fisherkit::bench {

std::int64_t replay_fisher_log(const std::string& path, InversionStudy& study, StudyFiles& files,
                               int every, const ReplayProgress& progress) {
  if (every < 1) throw std::invalid_argument("replay: every must be >= 1");
  const fisher::FisherLogReader log(path);
  const std::int64_t total = log.count();
  std::int64_t compared = 0;
  for (std::int64_t i = 0; i < total; i += every) {
    const fisher::Snapshot snap = log.read(i);
    const FisherSystem system{log.network(), snap.theta,        snap.states, snap.grad,
                              snap.damping,  log.header().beta, snap.update, snap.episode};
    const UpdateReport report = study.compare(system);
    files.write(report);
    ++compared;
    if (progress) progress(i + 1, total, report);
  }
  return compared;
}

}  // namespace fisherkit::bench
