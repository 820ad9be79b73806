#pragma once
// The study on a recorded run: every snapshot of a Fisher log (fisher_log.hpp) is compared as it
// was at training time, so a replay reproduces the live study's metrics (all but the times).

#include "fisherkit/bench/inversion_study.hpp"
#include "fisherkit/bench/study_files.hpp"

#include <cstdint>
#include <functional>
#include <string>

namespace fisherkit::bench {

/// Called after each compared snapshot: (snapshots done, snapshots in the log, its report).
using ReplayProgress = std::function<void(std::int64_t, std::int64_t, const UpdateReport&)>;

/// Compares every `every`-th snapshot of the log at `path` and writes its rows. Returns the number
/// of snapshots compared. Throws fisher::FisherLogError for an unreadable log.
std::int64_t replay_fisher_log(const std::string& path, InversionStudy& study, StudyFiles& files,
                               int every = 1, const ReplayProgress& progress = {});

}  // namespace fisherkit::bench
