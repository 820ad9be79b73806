#include "fisherkit/sweep/process.hpp"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <stdexcept>

namespace fisherkit::sweep {
namespace {

ChildExit decode(int status) {
  ChildExit e;
  if (WIFEXITED(status)) e.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  return e;
}

std::vector<char*> argv_of(const std::string& program, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  return argv;
}

// In the child, before exec: only async-signal-safe calls.
void redirect(int fd, int target) {
  if (fd >= 0) {
    if (::dup2(fd, target) < 0) ::_exit(126);
  } else {
    const int null = ::open("/dev/null", O_RDWR);
    if (null < 0 || ::dup2(null, target) < 0) ::_exit(126);
    ::close(null);
  }
}

}  // namespace

std::filesystem::path self_executable() {
  return std::filesystem::read_symlink("/proc/self/exe");
}

std::filesystem::path sibling_tool(const std::string& name) {
  return self_executable().parent_path() / name;
}

std::string ChildExit::describe() const {
  if (exit_code) return "exit status " + std::to_string(*exit_code);
  if (signal) return "signal " + std::to_string(*signal) + " (" + ::strsignal(*signal) + ")";
  return "unknown end";
}

pid_t spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
            const SpawnOptions& options) {
  const std::string path = program.string();
  auto argv = argv_of(path, args);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + ::strerror(errno));
  if (pid == 0) {
    if (options.terminate_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(125);  // the parent died before prctl took effect
    }
    // A fresh signal disposition: the parent's handlers do not survive exec, but its mask would.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    redirect(-1, 0);
    redirect(options.stdout_fd, 1);
    redirect(options.stderr_fd, 2);
    if (options.keep_fd >= 0) ::fcntl(options.keep_fd, F_SETFD, 0);
    ::execv(path.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

std::optional<ChildExit> poll_child(pid_t pid) {
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return decode(status);
    if (r == 0) return std::nullopt;
    if (errno != EINTR)
      throw std::runtime_error(std::string("waitpid failed: ") + ::strerror(errno));
  }
}

ChildExit wait_child(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw std::runtime_error(std::string("waitpid failed: ") + ::strerror(errno));
  }
  return decode(status);
}

Captured capture(const std::string& program, const std::vector<std::string>& args) {
  int out_pipe[2], err_pipe[2], exec_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0 ||
      ::pipe2(exec_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe failed: ") + ::strerror(errno));
  auto argv = argv_of(program, args);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + ::strerror(errno));
  if (pid == 0) {
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    redirect(-1, 0);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::execvp(program.c_str(), argv.data());
    const char failed = 1;
    (void)!::write(exec_pipe[1], &failed, 1);
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  ::close(exec_pipe[1]);
  Captured c;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* into[2] = {&c.out, &c.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        into[i]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  char failed = 0;
  c.started = ::read(exec_pipe[0], &failed, 1) != 1;
  ::close(exec_pipe[0]);
  c.exit = wait_child(pid);
  return c;
}

std::string utc_now() {
  const time_t now = ::time(nullptr);
  tm t{};
  ::gmtime_r(&now, &t);
  char buf[32];
  ::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &t);
  return buf;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace fisherkit::sweep
