#pragma once
// Runs one of the project's command-line tools the way a user would, without a shell, and hands
// back its exit code and both output streams. The streams go through files that belong to this
// process alone, because CTest runs tests in parallel.
#include "fisherkit/test_support/scratch_folder.hpp"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fisherkit::test_support {

struct ToolRun {
  int exit_code = -1;  ///< -1 when the tool did not exit normally
  int signal = 0;      ///< the signal that ended it, 0 when it exited
  std::string out;     ///< everything it wrote to stdout
  std::string err;     ///< everything it wrote to stderr
};

/// Splits a command line on blanks: for tests whose arguments hold no spaces.
inline std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

/// The full path of a tool built into the project's bin folder.
inline std::string tool_path(const std::string& tool) {
  return std::string(FISHERKIT_BIN_DIR) + "/" + tool;
}

/// Starts `program` with `args`, stdout to `out_file` and stderr to `err_file` (empty: /dev/null),
/// in `working_dir` (empty: this process's).
inline pid_t spawn_program(const std::string& program, const std::vector<std::string>& args,
                           const std::string& out_file, const std::string& err_file,
                           const std::string& working_dir = "") {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const auto redirect = [](const std::string& file, int target) {
      const int fd =
          ::open(file.empty() ? "/dev/null" : file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0 || ::dup2(fd, target) < 0) ::_exit(126);
      ::close(fd);
    };
    redirect(out_file, 1);
    redirect(err_file, 2);
    if (!working_dir.empty() && ::chdir(working_dir.c_str()) != 0) ::_exit(126);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for a child started by spawn_program and decodes how it ended.
inline ToolRun wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  }
  ToolRun r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

/// Runs `program` (a full path) to completion in `working_dir` and captures what it wrote.
inline ToolRun run_program(const std::string& program, const std::vector<std::string>& args,
                           const std::string& working_dir = "") {
  const auto base = std::filesystem::temp_directory_path() /
                    ("fisherkit_run_" + current_test_slug() + "_" + std::to_string(::getpid()));
  const std::string out_file = base.string() + ".out", err_file = base.string() + ".err";
  ToolRun r = wait_for(spawn_program(program, args, out_file, err_file, working_dir));
  r.out = read_file(out_file);
  r.err = read_file(err_file);
  std::filesystem::remove(out_file);
  std::filesystem::remove(err_file);
  return r;
}

/// Runs the project's `tool` from the bin folder to completion and captures what it wrote.
inline ToolRun run_tool(const std::string& tool, const std::vector<std::string>& args) {
  return run_program(tool_path(tool), args);
}

}  // namespace fisherkit::test_support
