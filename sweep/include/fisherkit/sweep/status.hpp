#pragma once
// What state each run of a sweep is in, from its folder (config.json, summary.json, episodes.csv,
// the sweep's attempts.jsonl and lock) and, for Slurm sweeps, from the queue.
//
//   done     summary.json says "completed" with all the planned episodes, or "time_budget" with
//            the run's training time at the planned budget
//   running  a process holds the run's lock (it is training), or Slurm says RUNNING
//   queued   a Slurm array task of it is pending
//   failed   its last attempt ended with a non-zero exit status or was killed (not interrupted),
//            summary.json says "fault", or its config.json is not the planned configuration
//   pending  none of these: not started yet, or interrupted (SIGTERM, SIGINT, SIGHUP, scancel,
//            a killed sweep) and resumable from its checkpoint

#include "fisherkit/sweep/plan.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fisherkit::sweep {

enum class RunStatus { done, running, queued, failed, pending };
std::string_view to_string(RunStatus s);

/// One line of a run's attempts.jsonl: an attempt of the sweep at running it, once it ended.
struct Attempt {
  std::string mode;     ///< "fresh" or "resume"
  std::string started;  ///< UTC, ISO 8601
  std::string ended;
  double seconds = 0;
  std::optional<int> exit_code;
  std::optional<int> signal;
  bool interrupted = false;  ///< ended by SIGTERM, SIGINT or SIGHUP: resumable, not a failure
  std::string host;
  std::string slurm_job;  ///< "JOB_TASK" when it ran as a Slurm array task
  nlohmann::json to_json() const;
  static Attempt from_json(const nlohmann::json& j);
};

/// Whether the signal that ended a run interrupts it (resumable) rather than failing it.
bool interrupting_signal(int signal);

/// What a run's folder says, without asking a scheduler.
struct RunFolderState {
  bool exists = false;
  bool has_config = false;
  std::string config_difference;  ///< "" when config.json is the planned configuration (or absent)
  std::string summary_status;     ///< "", "running", "completed", "time_budget" or "fault"
  std::string summary_message;
  bool completed = false;  ///< summary "completed" with the planned episodes, or at the budget
  bool stopped_at_budget = false;  ///< completed by reaching the planned time budget
  double training_seconds = 0;     ///< summary.json's wall_seconds: training time so far
  std::int64_t episodes_done = 0;  ///< rows of episodes.csv
  bool checkpoint = false;
  bool locked = false;      ///< a live process holds its lock
  std::string lock_holder;  ///< "pid P on HOST" as the holder wrote it
  std::optional<Attempt> last_attempt;
};

RunFolderState inspect_run(const std::filesystem::path& folder, const PlannedRun& run);

/// For every selected run whose folder holds a config.json other than the planned one: a line
/// naming the folder and the first differing fields. Empty when none conflicts.
std::vector<std::string> find_conflicts(const std::filesystem::path& sweep_dir,
                                        const std::vector<const PlannedRun*>& runs);

/// Where Slurm has a run: "RUNNING" or "PENDING" (etc.) and the task's id "JOB_TASK".
struct QueueState {
  std::string state;
  std::string reason;
  std::string task_id;
};

struct RunReport {
  const PlannedRun* run = nullptr;
  RunStatus status = RunStatus::pending;
  std::string reason;  ///< why (failed: the exit; pending: "not started" / "interrupted at ...")
  RunFolderState folder;
  std::optional<QueueState> queue;
  std::vector<std::string> log_tail;  ///< failed runs: the last lines of ngdqn.log
};

/// The run's status from its folder and (if any) its queue state.
RunReport classify(const PlannedRun& run, const RunFolderState& folder,
                   const std::optional<QueueState>& queue);

/// The last `lines` lines of a text file ("" lines dropped at the end), empty if unreadable.
std::vector<std::string> tail_lines(const std::filesystem::path& file, std::size_t lines);

struct SubmissionState {
  int number = 0;
  std::string array_job;
  std::string aggregate_job;
  std::size_t tasks = 0;
  std::string submitted;
  std::string
      aggregate_state;  ///< "PENDING (Dependency)", "RUNNING", "COMPLETED", "not in the queue"
};

struct SweepStatus {
  std::filesystem::path dir;
  std::string name;
  std::vector<RunReport> runs;
  std::size_t count(RunStatus s) const;
  std::vector<SubmissionState> submissions;  ///< Slurm submissions recorded in DIR/slurm/jobs.json
  std::string queue_error;                   ///< why squeue could not be asked ("" if it was)
  bool analysis_written = false;             ///< DIR/analysis/summary.json exists
  std::string analysis_time;                 ///< its modification time (UTC)
};

struct StatusOptions {
  std::size_t log_lines = 5;
  bool query_slurm = true;  ///< ask squeue/scontrol about recorded submissions
};

SweepStatus sweep_status(const std::filesystem::path& sweep_dir, const Plan& plan,
                         const StatusOptions& options = {});

/// The human report: counts, then failed runs with their last log lines, running, queued and
/// pending runs (at most `list` of each; 0: all), then the Slurm submissions and the analysis.
std::string status_text(const SweepStatus& status, std::size_t list = 20);
nlohmann::json status_json(const SweepStatus& status);

}  // namespace fisherkit::sweep
