#pragma once
// Records Fisher snapshots from live training into the fisher library's HDF5 log: an update
// observer that appends /snapshots/<i> (θ, batch, targets, g, d, α and the live solver's step x
// with its statistics) at every `every`-th update of the first `episodes` episodes.

#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/fisher/fisher_log.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace fisherkit::agent {

struct FisherLogSchedule {
  std::int64_t every = 1;      ///< log updates whose index is a multiple of this (≥ 1)
  std::int64_t episodes = -1;  ///< only updates of episodes < this; −1: every episode
};

/// Writes the snapshot of one natural-gradient update into `out` (reusing its storage): θ, batch,
/// targets, g, damping, learning rate, counters and the live solver's step with its statistics
/// (the residual history is not logged).
void fill_snapshot(const UpdateView& view, fisher::Snapshot& out);

class FisherLogRecorder {
 public:
  /// Creates the log for the trainer's network and configuration. With `resume_before_update`
  /// ≥ 0 an existing log at `path` is carried over, keeping the snapshots of updates before that
  /// index (those a resumed run would otherwise write twice). Throws fisher::FisherLogError.
  FisherLogRecorder(const std::string& path, const Trainer& trainer, FisherLogSchedule schedule,
                    std::int64_t resume_before_update = -1);
  ~FisherLogRecorder();

  /// The observer: appends a snapshot when the schedule selects this update.
  void operator()(const UpdateView& view);
  bool selects(std::int64_t update, std::int64_t episode) const;
  std::int64_t count() const;
  void close();

 private:
  FisherLogSchedule schedule_;
  std::unique_ptr<fisher::FisherLogWriter> writer_;
  fisher::Snapshot scratch_;
};

}  // namespace fisherkit::agent
