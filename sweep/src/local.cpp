#include "fisherkit/sweep/local.hpp"

#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "fisherkit/sweep/status.hpp"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <string.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <ostream>
#include <thread>

namespace fisherkit::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;

void on_stop(int signal) {
  if (g_stop == 0) g_stop = signal;
}

void write_all(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void append_line(const fs::path& file, const std::string& line) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return;
  write_all(fd, line + "\n");
  ::fsync(fd);
  ::close(fd);
}

std::string command_line(const fs::path& program, const std::vector<std::string>& args) {
  std::string s = program.string();
  for (const auto& a : args) s += " " + a;
  return s;
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

void sleep_ms(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (int s : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(s, &sa, nullptr);
}

int stop_requested() {
  return g_stop;
}

StartResult start_run(const Plan& plan, const PlannedRun& run, const ExecContext& context) {
  StartResult result;
  const fs::path folder = run_dir(context.sweep_dir, run);
  fs::create_directories(folder);
  const int lock_fd = ::open((folder / kLock).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0)
    throw std::runtime_error("cannot open " + (folder / kLock).string() + ": " + ::strerror(errno));
  if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd);
    const auto s = inspect_run(folder, run);
    result.outcome = StartOutcome::busy;
    result.message = s.lock_holder.empty() ? "another process" : s.lock_holder;
    return result;
  }
  const auto release = [&] { ::close(lock_fd); };
  const auto state = inspect_run(folder, run);
  if (!state.config_difference.empty()) {
    release();
    result.outcome = StartOutcome::conflict;
    result.message =
        folder.string() + " holds a run of another configuration (" + state.config_difference + ")";
    return result;
  }
  if (state.completed) {
    release();
    result.outcome = StartOutcome::already_done;
    return result;
  }
  const std::string holder =
      "pid " + std::to_string(::getpid()) + " on " + host_name() +
      (context.slurm_job.empty() ? "" : " (Slurm task " + context.slurm_job + ")");
  if (::ftruncate(lock_fd, 0) == 0) write_all(lock_fd, holder + "\n");

  ActiveRun a;
  a.run = &run;
  a.folder = folder;
  a.slurm_job = context.slurm_job;
  a.lock_fd = lock_fd;
  a.mode = state.has_config ? "resume" : "fresh";
  const auto args =
      state.has_config ? resume_arguments(run, folder) : fresh_arguments(plan, run, folder);
  a.log_fd = ::open((folder / kRunLog).c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (a.log_fd < 0) {
    release();
    throw std::runtime_error("cannot open " + (folder / kRunLog).string() + ": " +
                             ::strerror(errno));
  }
  a.started = utc_now();
  std::string header = "==== sweep " + a.started + " on " + host_name() + ": " + a.mode;
  if (state.has_config)
    header += " (episodes.csv holds " + std::to_string(state.episodes_done) + " of " +
              std::to_string(run.episodes) + " episodes; " +
              (state.checkpoint ? "from checkpoint.bin" : "no checkpoint.bin: starts over") + ")";
  if (!context.slurm_job.empty()) header += ", Slurm task " + context.slurm_job;
  write_all(a.log_fd, header + "\n==== " + command_line(context.ngdqn, args) + "\n");
  a.start = Clock::now();
  SpawnOptions options;
  options.stdout_fd = a.log_fd;
  options.stderr_fd = a.log_fd;
  options.keep_fd = lock_fd;  // the lock lives as long as the training does
  options.terminate_with_parent = true;
  a.pid = spawn(context.ngdqn, args, options);
  result.active = a;
  return result;
}

EndResult finish_run(ActiveRun& a, const ChildExit& exit, bool stopped) {
  EndResult e;
  e.exit = exit;
  e.completed = exit.ok();
  e.interrupted = !e.completed && (stopped || (exit.signal && interrupting_signal(*exit.signal)));
  e.seconds = std::chrono::duration<double>(Clock::now() - a.start).count();
  Attempt at;
  at.mode = a.mode;
  at.started = a.started;
  at.ended = utc_now();
  at.seconds = e.seconds;
  at.exit_code = exit.exit_code;
  at.signal = exit.signal;
  at.interrupted = e.interrupted;
  at.host = host_name();
  at.slurm_job = a.slurm_job;
  write_all(a.log_fd, "==== sweep " + at.ended + ": ngdqn ended with " + exit.describe() +
                          " after " + seconds_text(e.seconds) +
                          (e.interrupted ? " (interrupted: resumable)" : "") + "\n");
  ::close(a.log_fd);
  a.log_fd = -1;
  append_line(a.folder / kAttempts, at.to_json().dump());
  ::close(a.lock_fd);
  a.lock_fd = -1;
  return e;
}

int execute_one(const Plan& plan, const PlannedRun& run, const ExecContext& context,
                std::ostream& log) {
  const auto started = start_run(plan, run, context);
  switch (started.outcome) {
    case StartOutcome::busy:
      log << "sweep: " << run.name << " is being run by " << started.message << ": nothing to do\n";
      return 0;
    case StartOutcome::already_done: log << "sweep: " << run.name << " is done already\n"; return 0;
    case StartOutcome::conflict:
      log << "sweep: " << started.message << "\n";
      append_line(run_dir(context.sweep_dir, run) / kRunLog,
                  "==== sweep " + utc_now() + ": " + started.message);
      return 2;
    case StartOutcome::started: break;
  }
  ActiveRun a = *started.active;
  log << "sweep: " << run.name << ": " << a.mode << " (pid " << a.pid << "), log "
      << (run_dir(context.sweep_dir, run) / kRunLog).string() << std::endl;
  bool forwarded = false;
  std::optional<ChildExit> exit;
  while (!(exit = poll_child(a.pid))) {
    if (stop_requested() && !forwarded) {
      ::kill(a.pid, SIGTERM);
      forwarded = true;
    }
    sleep_ms(100);
  }
  const auto end = finish_run(a, *exit, forwarded || stop_requested() != 0);
  if (end.completed) {
    log << "sweep: " << run.name << ": completed in " << seconds_text(end.seconds) << "\n";
    return 0;
  }
  log << "sweep: " << run.name << ": ngdqn ended with " << exit->describe() << " after "
      << seconds_text(end.seconds) << (end.interrupted ? " (interrupted: resumable)" : "")
      << "; last lines of its log:\n";
  for (const auto& line : tail_lines(run_dir(context.sweep_dir, run) / kRunLog, 8))
    log << "  | " << line << "\n";
  if (stop_requested()) return 128 + stop_requested();
  if (exit->exit_code) return *exit->exit_code;
  return 128 + exit->signal.value_or(0);
}

std::string write_analysis(const fs::path& sweep_dir, bool figures, bool paper_reference) {
  try {
    const auto folders = analysis::find_run_folders(runs_dir(sweep_dir));
    if (folders.empty()) return "no run folder holds episodes yet";
    analysis::RunsOptions options;
    options.out_dir = analysis_dir(sweep_dir);
    options.figures = figures;
    options.paper_reference = paper_reference;
    analysis::summarize_runs(folders, options);
    return "";
  } catch (const analysis::PlotError& e) {
    return std::string("figures failed (the tables were written): ") + e.what();
  } catch (const std::exception& e) {
    return e.what();
  }
}

int run_local(const Plan& plan, const std::vector<const PlannedRun*>& runs,
              const ExecContext& context, const LocalOptions& options, std::ostream& log) {
  struct Queued {
    const PlannedRun* run;
    Clock::time_point retry_after;
    bool told_busy = false;
  };
  std::deque<Queued> queue;
  std::size_t already = 0;
  for (const auto* r : runs) {
    if (inspect_run(run_dir(context.sweep_dir, *r), *r).completed)
      ++already;
    else
      queue.push_back({r, Clock::now()});
  }
  const std::size_t to_run = queue.size();
  log << "sweep: " << runs.size() << " runs: " << already << " done already, " << to_run
      << " to run, " << options.jobs << " at a time" << std::endl;
  std::vector<ActiveRun> active;
  std::size_t started_count = 0, completed = 0, failed = 0, skipped = 0;
  std::vector<std::string> failures;
  const auto index = [&](std::size_t k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "[%zu/%zu]", k, to_run);
    return std::string(buf);
  };
  const auto report_end = [&](ActiveRun& a, const ChildExit& exit, bool stopped) {
    const auto e = finish_run(a, exit, stopped);
    if (e.completed) {
      ++completed;
      log << "sweep: done     " << a.run->name << " in " << seconds_text(e.seconds) << std::endl;
    } else if (e.interrupted) {
      log << "sweep: stopped  " << a.run->name << " (" << exit.describe() << "; resumable)"
          << std::endl;
    } else {
      ++failed;
      failures.push_back(a.run->name);
      log << "sweep: FAILED   " << a.run->name << ": ngdqn ended with " << exit.describe()
          << " after " << seconds_text(e.seconds) << std::endl;
      for (const auto& line : tail_lines(run_dir(context.sweep_dir, *a.run) / kRunLog, 5))
        log << "  | " << line << "\n";
    }
  };

  while (!queue.empty() || !active.empty()) {
    if (stop_requested()) break;
    for (std::size_t i = 0; i < active.size();) {
      if (const auto exit = poll_child(active[i].pid)) {
        report_end(active[i], *exit, false);
        active.erase(active.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    const auto now = Clock::now();
    for (auto it = queue.begin();
         it != queue.end() && static_cast<int>(active.size()) < options.jobs;) {
      if (it->retry_after > now) {
        ++it;
        continue;
      }
      auto s = start_run(plan, *it->run, context);
      if (s.outcome == StartOutcome::started) {
        ++started_count;
        log << "sweep: " << index(started_count) << " " << s.active->mode << " " << it->run->name
            << std::endl;
        active.push_back(*s.active);
        it = queue.erase(it);
      } else if (s.outcome == StartOutcome::already_done) {
        ++skipped;
        log << "sweep: done by another process: " << it->run->name << std::endl;
        it = queue.erase(it);
      } else if (s.outcome == StartOutcome::conflict) {
        ++failed;
        failures.push_back(it->run->name);
        log << "sweep: FAILED   " << s.message << std::endl;
        it = queue.erase(it);
      } else {  // busy: another process runs it; look again later
        if (!it->told_busy)
          log << "sweep: waiting for " << it->run->name << " (run by " << s.message << ")"
              << std::endl;
        it->told_busy = true;
        it->retry_after = now + std::chrono::seconds(2);
        ++it;
      }
    }
    sleep_ms(100);
  }

  if (const int sig = stop_requested()) {
    log << "sweep: stopping on signal " << sig << " (" << ::strsignal(sig) << "): " << active.size()
        << " running runs get SIGTERM and resume on the next `sweep run`" << std::endl;
    for (auto& a : active) ::kill(a.pid, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (!active.empty()) {
      for (std::size_t i = 0; i < active.size();) {
        if (const auto exit = poll_child(active[i].pid)) {
          report_end(active[i], *exit, true);
          active.erase(active.begin() + static_cast<std::ptrdiff_t>(i));
        } else {
          ++i;
        }
      }
      if (Clock::now() > deadline)
        for (auto& a : active) ::kill(a.pid, SIGKILL);
      sleep_ms(100);
    }
    return 128 + sig;
  }

  log << "sweep: " << completed << " completed, " << failed << " failed"
      << (skipped ? ", " + std::to_string(skipped) + " done by another process" : "") << "; "
      << already + completed + skipped << " of " << runs.size() << " runs done" << std::endl;
  for (const auto& f : failures) log << "sweep: failed: " << f << "\n";
  int code = failed > 0 ? 1 : 0;
  if (options.analysis) {
    const auto problem =
        write_analysis(context.sweep_dir, options.figures, plan.spec.paper_reference);
    if (problem.empty()) {
      log << "sweep: analysis in " << analysis_dir(context.sweep_dir).string() << std::endl;
    } else {
      log << "sweep: analysis: " << problem << std::endl;
      code = 1;
    }
  }
  return code;
}

}  // namespace fisherkit::sweep
