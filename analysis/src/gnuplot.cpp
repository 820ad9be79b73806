#include "fisherkit/analysis/gnuplot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "fisherkit/analysis/errors.hpp"

namespace fisherkit::analysis {
namespace {

struct ChildResult {
  bool started = false;
  int start_errno = 0;
  int status = 0;
  std::string stderr_text;
};

// fork + exec rather than std::system: no shell quoting of paths, and stderr comes back to us.
ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& workdir) {
  ChildResult result;
  int err_pipe[2];
  int exec_pipe[2];  // close-on-exec: readable data means exec (or chdir) failed, with errno
  if (::pipe(err_pipe) != 0) {
    result.start_errno = errno;
    return result;
  }
  if (::pipe2(exec_pipe, O_CLOEXEC) != 0) {
    result.start_errno = errno;
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    return result;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string dir = workdir.string();
  const pid_t pid = ::fork();
  if (pid < 0) {
    result.start_errno = errno;
    for (int fd : {err_pipe[0], err_pipe[1], exec_pipe[0], exec_pipe[1]}) ::close(fd);
    return result;
  }
  if (pid == 0) {
    ::close(err_pipe[0]);
    ::close(exec_pipe[0]);
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      ::dup2(devnull, STDIN_FILENO);
      ::dup2(devnull, STDOUT_FILENO);
    }
    ::dup2(err_pipe[1], STDERR_FILENO);
    if (dir.empty() || ::chdir(dir.c_str()) == 0) ::execvp(args[0], args.data());
    const int e = errno;
    [[maybe_unused]] auto ignored = ::write(exec_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(err_pipe[1]);
  ::close(exec_pipe[1]);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(err_pipe[0], buffer, sizeof buffer)) > 0 || (n < 0 && errno == EINTR)) {
    if (n > 0) result.stderr_text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(err_pipe[0]);
  int child_errno = 0;
  const bool exec_failed = ::read(exec_pipe[0], &child_errno, sizeof child_errno) ==
                           static_cast<ssize_t>(sizeof child_errno);
  ::close(exec_pipe[0]);
  while (::waitpid(pid, &result.status, 0) < 0 && errno == EINTR) {
  }
  result.started = !exec_failed;
  result.start_errno = exec_failed ? child_errno : 0;
  return result;
}

}  // namespace

bool gnuplot_available(const std::string& executable) {
  const auto r = run_child({executable, "--version"}, {});
  return r.started && WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0;
}

void run_gnuplot(const std::filesystem::path& script, const std::string& executable) {
  const auto dir = script.has_parent_path() ? script.parent_path() : std::filesystem::path(".");
  const auto r = run_child({executable, script.filename().string()}, dir);
  if (!r.started) {
    throw PlotError("cannot run '" + executable + "' for " + script.string() + ": " +
                    std::strerror(r.start_errno) +
                    " (install gnuplot, e.g. Debian's gnuplot-nox, or pass its path)");
  }
  if (!WIFEXITED(r.status) || WEXITSTATUS(r.status) != 0) {
    const std::string how = WIFEXITED(r.status)
                                ? "exited with status " + std::to_string(WEXITSTATUS(r.status))
                                : "was killed by signal " + std::to_string(WTERMSIG(r.status));
    throw PlotError("gnuplot " + how + " on " + script.string() + ":\n" + r.stderr_text);
  }
}

std::string gnuplot_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string wrap_png_and_svg(const std::string& stem, const std::string& plot_commands,
                             const GnuplotOptions& options) {
  const std::string size = std::to_string(options.width) + "," + std::to_string(options.height);
  std::string s;
  s += "# Draws " + stem + ".png and " + stem + ".svg. Rerun with: gnuplot " + stem + ".gp\n";
  s += "do for [format in \"png svg\"] {\n";
  s += "  if (format eq \"png\") {\n";
  s += "    set terminal pngcairo size " + size +
       " enhanced font \"DejaVu Sans,12\" background rgb \"white\"\n";
  s += "  } else {\n";
  s += "    set terminal svg size " + size +
       " dynamic enhanced font \"DejaVu Sans,12\" background rgb \"white\"\n";
  s += "  }\n";
  s += "  set output \"" + stem + ".\".format\n";
  s += plot_commands;
  s += "  set output\n";
  s += "}\n";
  return s;
}

}  // namespace fisherkit::analysis
