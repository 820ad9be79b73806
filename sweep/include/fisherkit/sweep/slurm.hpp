#pragma once
// The Slurm backend: one job-array script per submission (one task per run, per-task logs), an
// aggregation job that runs `analyze runs` once every task succeeded (--dependency=afterok), the
// submissions recorded in DIR/slurm/jobs.json, and the queue as squeue reports it.
//
//   DIR/slurm/jobs.json                    {"submissions": [{number, array_job, aggregate_job,
//                                           runs: [names by task index], submitted}]}
//   DIR/slurm/submit-K/spec.json           the spec the tasks plan from
//   DIR/slurm/submit-K/array.sh            the job array: task i runs runs[i] with `sweep task`
//   DIR/slurm/submit-K/aggregate.sh        `analyze runs DIR --out DIR/analysis`
//   DIR/slurm/submit-K/logs/ARRAY_TASK.out, aggregate_JOB.out

#include "fisherkit/sweep/plan.hpp"
#include "fisherkit/sweep/status.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fisherkit::sweep {

struct SlurmOptions {
  std::string partition;
  std::string time;  ///< --time (both jobs)
  std::string mem;   ///< --mem (array tasks)
  int cpus_per_task = 1;
  int max_parallel = 0;                  ///< array throttle `%K` (0: none)
  std::vector<std::string> sbatch_args;  ///< extra `#SBATCH` lines of both jobs, e.g. --account=A
  std::string job_name;                  ///< default: "sweep-<spec name>"
};

struct SubmissionScripts {
  int number = 0;
  std::filesystem::path folder;  ///< DIR/slurm/submit-K
  std::vector<std::string> runs;
  std::string array_script;
  std::string aggregate_script;
  std::vector<std::string> array_sbatch;      ///< sbatch arguments before the script
  std::vector<std::string> aggregate_sbatch;  ///< ditto; "--dependency=afterok:ARRAY" added later
};

/// The scripts of submission `number` of `runs` (absolute paths throughout).
SubmissionScripts make_submission(const Plan& plan, const std::vector<const PlannedRun*>& runs,
                                  const std::filesystem::path& sweep_dir, int number,
                                  const SlurmOptions& options,
                                  const std::filesystem::path& sweep_exe,
                                  const std::filesystem::path& analyze_exe);

struct RecordedSubmission {
  int number = 0;
  std::string array_job;
  std::string aggregate_job;
  std::vector<std::string> runs;
  std::string submitted;
};
std::vector<RecordedSubmission> read_submissions(const std::filesystem::path& sweep_dir);
void write_submissions(const std::filesystem::path& sweep_dir,
                       const std::vector<RecordedSubmission>& submissions);

/// One line of `squeue -h -r -o %F|%K|%T|%r`: array job id (the job id for other jobs), task
/// index ("N/A" for other jobs), state, reason.
struct QueueEntry {
  std::string job;
  std::string task;
  std::string state;
  std::string reason;
};
std::vector<QueueEntry> parse_squeue(const std::string& text);
/// This user's jobs in the queue; std::runtime_error with squeue's message if it fails.
std::vector<QueueEntry> query_queue();
/// JobState of a job the controller still knows (scontrol show job), "" if it does not.
std::string finished_job_state(const std::string& job);
/// The job id `sbatch --parsable` printed ("123" or "123;cluster").
std::string parse_sbatch_id(const std::string& out);

/// Per run name, its queue state across the recorded submissions.
std::map<std::string, QueueState> queue_by_run(const std::vector<RecordedSubmission>& submissions,
                                               const std::vector<QueueEntry>& queue);

struct SubmitResult {
  int exit_code = 0;
  std::string message;
};

/// `sweep submit`: every selected run that is not done, running or queued goes into one new
/// job array, then the aggregation job. `dry_run`: prints the scripts and writes nothing.
SubmitResult submit(const Plan& plan, const std::vector<const PlannedRun*>& selected,
                    const std::filesystem::path& sweep_dir, const SlurmOptions& options,
                    bool dry_run, std::ostream& out);

/// A path quoted for bash.
std::string shell_quote(const std::string& s);

}  // namespace fisherkit::sweep
