#pragma once
// Running runs on this machine: one run as a child `ngdqn train` process (fresh, or resumed from
// its folder), N at a time for `sweep run`, one for a Slurm array task (`sweep task`).
//
// Each attempt takes the run's lock (DIR/runs/NAME/sweep.lock, flock; the ngdqn child holds it
// too, so a run stays locked while its training lives), appends its output to ngdqn.log after a
// header line, and when it ends appends a line to attempts.jsonl. The child gets SIGTERM if the
// sweep dies, so rerunning the same command after any kill resumes every unfinished run from its
// last checkpoint. SIGINT, SIGTERM and SIGHUP stop the sweep: the children get SIGTERM and their
// attempts are recorded as interrupted.

#include "fisherkit/sweep/plan.hpp"
#include "fisherkit/sweep/process.hpp"

#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace fisherkit::sweep {

struct ExecContext {
  std::filesystem::path sweep_dir;  ///< absolute
  std::filesystem::path ngdqn;      ///< the ngdqn executable
  std::string slurm_job;            ///< "JOB_TASK" for a Slurm array task, else ""
};

/// A started attempt.
struct ActiveRun {
  const PlannedRun* run = nullptr;
  std::filesystem::path folder;
  std::string slurm_job;
  pid_t pid = -1;
  int lock_fd = -1;
  int log_fd = -1;
  std::string mode;  ///< "fresh" or "resume"
  std::string started;
  std::chrono::steady_clock::time_point start;
};

enum class StartOutcome { started, already_done, busy, conflict };

struct StartResult {
  StartOutcome outcome = StartOutcome::started;
  std::optional<ActiveRun> active;
  std::string message;  ///< busy: who holds it; conflict: the differing fields
};

/// Takes the lock and starts the run's ngdqn (resume when its folder holds a config.json).
StartResult start_run(const Plan& plan, const PlannedRun& run, const ExecContext& context);

struct EndResult {
  ChildExit exit;
  bool completed = false;    ///< ngdqn exited 0
  bool interrupted = false;  ///< stopped by us or by an interrupting signal
  double seconds = 0;
};

/// Records the attempt (attempts.jsonl, a footer in ngdqn.log) and releases the lock.
EndResult finish_run(ActiveRun& active, const ChildExit& exit, bool stopped);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that ask the sweep to stop.
void install_stop_handlers();
/// The signal that asked the sweep to stop, 0 if none.
int stop_requested();

/// `sweep task`: runs one run to its end. Returns 0 when it completed (or was already done or is
/// being run by another process), ngdqn's exit status when it failed, 2 on a configuration
/// conflict, 128 + signal when stopped.
int execute_one(const Plan& plan, const PlannedRun& run, const ExecContext& context,
                std::ostream& log);

struct LocalOptions {
  int jobs = 1;
  bool analysis = true;  ///< write DIR/analysis/ at the end
  bool figures = true;
};

/// `sweep run`: runs every selected run that is not done, `jobs` at a time, in plan order; runs
/// another process holds are waited for. Then the analysis over every run folder of the sweep.
/// Returns 0 when every selected run is done, 1 when some failed (or the analysis failed), 128 +
/// signal when stopped.
int run_local(const Plan& plan, const std::vector<const PlannedRun*>& runs,
              const ExecContext& context, const LocalOptions& options, std::ostream& log);

/// Writes DIR/analysis/ with the analysis library over every run folder of the sweep (with the
/// paper's Figure 2 scores when `paper_reference`). Returns "" or what went wrong.
std::string write_analysis(const std::filesystem::path& sweep_dir, bool figures,
                           bool paper_reference = false);

}  // namespace fisherkit::sweep
