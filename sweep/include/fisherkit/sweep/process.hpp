#pragma once
// Child processes: the `ngdqn train` runs, and the Slurm commands (sbatch, squeue, scontrol).

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fisherkit::sweep {

/// The running executable (/proc/self/exe).
std::filesystem::path self_executable();
/// A tool built beside the running executable (build/bin/ngdqn, build/bin/analyze).
std::filesystem::path sibling_tool(const std::string& name);

struct ChildExit {
  std::optional<int> exit_code;  ///< set when it exited
  std::optional<int> signal;     ///< set when a signal ended it
  bool ok() const { return exit_code && *exit_code == 0; }
  std::string describe() const;  ///< "exit status 1", "signal 15 (Terminated)"
};

struct SpawnOptions {
  int stdout_fd = -1;  ///< -1: /dev/null
  int stderr_fd = -1;  ///< -1: /dev/null
  int keep_fd = -1;    ///< a descriptor the child keeps open across exec (the run's lock)
  /// The child gets SIGTERM when this process dies, even by SIGKILL (so a killed sweep leaves no
  /// orphan training behind: the rerun resumes it from its checkpoint).
  bool terminate_with_parent = false;
};

/// Starts `program` (a path) with `args`, stdin from /dev/null. std::runtime_error if fork fails.
pid_t spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
            const SpawnOptions& options);
/// The child's end if it has ended, without blocking.
std::optional<ChildExit> poll_child(pid_t pid);
/// Waits for the child to end (retrying on EINTR).
ChildExit wait_child(pid_t pid);

struct Captured {
  ChildExit exit;
  std::string out;
  std::string err;
  bool started = true;  ///< false when the program could not be executed (not on PATH)
};
/// Runs `program` (looked up on PATH when it has no '/') to its end and captures both streams.
Captured capture(const std::string& program, const std::vector<std::string>& args);

/// "2024-05-01T12:00:00Z".
std::string utc_now();
/// This machine's host name.
std::string host_name();

}  // namespace fisherkit::sweep
