#include "fisherkit/sweep/status.hpp"

#include "fisherkit/sweep/process.hpp"
#include "fisherkit/sweep/slurm.hpp"

#include "fisherkit/agent/progress.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>

namespace fisherkit::sweep {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::optional<json> read_json_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string difference(const json& found, const json& planned) {
  std::vector<std::string> keys;
  for (const auto& [k, v] : planned.items())
    if (!found.contains(k) || found[k] != v)
      keys.push_back(k + ": " + (found.contains(k) ? found[k].dump() : "missing") +
                     " in the folder, " + v.dump() + " planned");
  for (const auto& [k, v] : found.items())
    if (!planned.contains(k)) keys.push_back(k + ": in the folder, not a field of this ngdqn");
  std::string s;
  for (std::size_t i = 0; i < keys.size() && i < 3; ++i) s += (i ? "; " : "") + keys[i];
  if (keys.size() > 3) s += "; and " + std::to_string(keys.size() - 3) + " more";
  return s;
}

std::string mtime_utc(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return "";
  tm u{};
  ::gmtime_r(&st.st_mtime, &u);
  char buf[32];
  ::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &u);
  return buf;
}

// A budgeted run's progress is as much its training time as its episodes: the budget, not the
// episode count, is what ends it. Without a checkpoint that time is lost (the run restarts).
std::string progress(const RunFolderState& f, const PlannedRun& run) {
  std::string s =
      std::to_string(f.episodes_done) + "/" + std::to_string(run.episodes) + " episodes";
  if (f.stopped_at_budget)
    s += " (stopped at its time budget, " + agent::format_duration(run.time_budget_seconds) + ")";
  else if (run.time_budget_seconds > 0 && f.training_seconds > 0 && (f.checkpoint || f.locked))
    s += " (" + agent::format_duration(f.training_seconds) + " of its " +
         agent::format_duration(run.time_budget_seconds) + " time budget)";
  return s;
}

}  // namespace

std::string_view to_string(RunStatus s) {
  switch (s) {
    case RunStatus::done: return "done";
    case RunStatus::running: return "running";
    case RunStatus::queued: return "queued";
    case RunStatus::failed: return "failed";
    case RunStatus::pending: return "pending";
  }
  return "unknown";
}

bool interrupting_signal(int signal) {
  return signal == SIGTERM || signal == SIGINT || signal == SIGHUP;
}

json Attempt::to_json() const {
  json j = {{"mode", mode},
            {"started", started},
            {"ended", ended},
            {"seconds", seconds},
            {"exit_code", exit_code ? json(*exit_code) : json(nullptr)},
            {"signal", signal ? json(*signal) : json(nullptr)},
            {"interrupted", interrupted},
            {"host", host}};
  j["slurm_job"] = slurm_job.empty() ? json(nullptr) : json(slurm_job);
  return j;
}

Attempt Attempt::from_json(const json& j) {
  Attempt a;
  a.mode = j.value("mode", "");
  a.started = j.value("started", "");
  a.ended = j.value("ended", "");
  a.seconds = j.contains("seconds") && j["seconds"].is_number() ? j["seconds"].get<double>() : 0;
  if (j.contains("exit_code") && j["exit_code"].is_number_integer())
    a.exit_code = j["exit_code"].get<int>();
  if (j.contains("signal") && j["signal"].is_number_integer()) a.signal = j["signal"].get<int>();
  a.interrupted = j.value("interrupted", false);
  a.host = j.value("host", "");
  if (j.contains("slurm_job") && j["slurm_job"].is_string())
    a.slurm_job = j["slurm_job"].get<std::string>();
  return a;
}

std::vector<std::string> tail_lines(const fs::path& file, std::size_t lines) {
  std::ifstream in(file, std::ios::binary);
  if (!in || lines == 0) return {};
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::int64_t>(in.tellg());
  const std::int64_t from = size > 65536 ? size - 65536 : 0;
  in.seekg(from);
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<std::string> all;
  std::istringstream ss(text);
  for (std::string line; std::getline(ss, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // ngdqn's progress bar redraws with '\r': keep the last redraw.
    if (const auto cr = line.rfind('\r'); cr != std::string::npos) line = line.substr(cr + 1);
    all.push_back(line);
  }
  if (from > 0 && !all.empty()) all.erase(all.begin());  // a partial first line
  while (!all.empty() && all.back().empty()) all.pop_back();
  if (all.size() > lines) all.erase(all.begin(), all.end() - static_cast<std::ptrdiff_t>(lines));
  return all;
}

RunFolderState inspect_run(const fs::path& folder, const PlannedRun& run) {
  RunFolderState s;
  std::error_code ec;
  s.exists = fs::is_directory(folder, ec);
  if (!s.exists) return s;
  if (const auto config = read_json_file(folder / "config.json")) {
    s.has_config = true;
    if (*config != run.config_json) {
      s.config_difference = config->is_object() ? difference(*config, run.config_json)
                                                : std::string("config.json is not an object");
    }
  } else if (fs::exists(folder / "config.json", ec)) {
    s.has_config = true;
    s.config_difference = "config.json is not readable JSON";
  }
  if (const auto summary = read_json_file(folder / "summary.json");
      summary && summary->is_object()) {
    s.summary_status = summary->value("status", "");
    s.summary_message = summary->value("message", "");
    const bool all = summary->contains("episodes") && (*summary)["episodes"].is_number_integer() &&
                     (*summary)["episodes"].get<std::int64_t>() == run.episodes;
    // A budget counts only while the spec still asks for it (a raised one resumes the run).
    const double wall = summary->contains("wall_seconds") && (*summary)["wall_seconds"].is_number()
                            ? (*summary)["wall_seconds"].get<double>()
                            : 0.0;
    s.training_seconds = wall;
    s.stopped_at_budget = s.summary_status == "time_budget" && run.time_budget_seconds > 0 &&
                          wall >= run.time_budget_seconds && s.config_difference.empty();
    s.completed = (s.summary_status == "completed" && all && s.config_difference.empty()) ||
                  s.stopped_at_budget;
  }
  {
    const std::string csv = read_text(folder / "episodes.csv");
    std::int64_t newlines = 0;
    for (char c : csv) newlines += c == '\n';
    s.episodes_done = newlines > 0 ? newlines - 1 : 0;
  }
  s.checkpoint = fs::exists(folder / "checkpoint.bin", ec);
  const int fd = ::open((folder / kLock).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
      s.locked = true;
      std::string holder = read_text(folder / kLock);
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      s.lock_holder = holder;
    }
    ::close(fd);
  }
  const auto lines = tail_lines(folder / kAttempts, 1);
  if (!lines.empty()) {
    try {
      s.last_attempt = Attempt::from_json(json::parse(lines.back()));
    } catch (const json::exception&) {
    }
  }
  return s;
}

std::vector<std::string> find_conflicts(const fs::path& sweep_dir,
                                        const std::vector<const PlannedRun*>& runs) {
  std::vector<std::string> out;
  for (const auto* r : runs) {
    const auto folder = run_dir(sweep_dir, *r);
    const auto s = inspect_run(folder, *r);
    if (!s.config_difference.empty())
      out.push_back(folder.string() + " holds a run of another configuration (" +
                    s.config_difference + "): move it away, or make the spec match it");
  }
  return out;
}

RunReport classify(const PlannedRun& run, const RunFolderState& f,
                   const std::optional<QueueState>& queue) {
  RunReport r;
  r.run = &run;
  r.folder = f;
  r.queue = queue;
  const bool queue_running = queue && (queue->state == "RUNNING" || queue->state == "COMPLETING" ||
                                       queue->state == "CONFIGURING");
  if (f.completed) {
    r.status = RunStatus::done;
    r.reason = progress(f, run);
  } else if (f.locked || queue_running) {
    r.status = RunStatus::running;
    r.reason = progress(f, run);
    if (!f.lock_holder.empty()) r.reason += ", " + f.lock_holder;
    if (queue) r.reason += ", Slurm task " + queue->task_id;
  } else if (queue) {
    r.status = RunStatus::queued;
    r.reason = "Slurm task " + queue->task_id + " " + queue->state +
               (queue->reason.empty() || queue->reason == "None" ? "" : " (" + queue->reason + ")");
  } else if (!f.config_difference.empty()) {
    r.status = RunStatus::failed;
    r.reason = "its folder holds another configuration: " + f.config_difference;
  } else if (f.summary_status == "fault") {
    r.status = RunStatus::failed;
    r.reason = "training fault at " + progress(f, run) + ": " + f.summary_message;
  } else if (f.last_attempt && !f.last_attempt->interrupted &&
             !(f.last_attempt->exit_code && *f.last_attempt->exit_code == 0)) {
    r.status = RunStatus::failed;
    const auto& a = *f.last_attempt;
    ChildExit e{a.exit_code, a.signal};
    r.reason = "ngdqn ended with " + e.describe() + " at " + progress(f, run) + " (" + a.ended +
               (a.slurm_job.empty() ? "" : ", Slurm task " + a.slurm_job) + ")";
  } else {
    r.status = RunStatus::pending;
    if (!f.has_config) {
      r.reason = "not started";
    } else if (f.last_attempt && f.last_attempt->interrupted) {
      r.reason = "interrupted at " + progress(f, run) +
                 (f.checkpoint ? ", resumes from its checkpoint" : ", restarts (no checkpoint)");
    } else {
      r.reason = "partly done: " + progress(f, run) +
                 (f.checkpoint ? ", resumes from its checkpoint" : ", restarts (no checkpoint)");
    }
  }
  return r;
}

std::size_t SweepStatus::count(RunStatus s) const {
  std::size_t n = 0;
  for (const auto& r : runs) n += r.status == s;
  return n;
}

SweepStatus sweep_status(const fs::path& sweep_dir, const Plan& plan,
                         const StatusOptions& options) {
  SweepStatus st;
  st.dir = sweep_dir;
  st.name = plan.spec.name;
  const auto submissions = read_submissions(sweep_dir);
  std::vector<QueueEntry> queue;
  if (!submissions.empty() && options.query_slurm) {
    try {
      queue = query_queue();
    } catch (const std::exception& e) {
      st.queue_error = e.what();
    }
  }
  const auto by_run = queue_by_run(submissions, queue);
  for (const auto& run : plan.runs) {
    const auto folder = run_dir(sweep_dir, run);
    const auto it = by_run.find(run.name);
    RunReport r =
        classify(run, inspect_run(folder, run),
                 it == by_run.end() ? std::nullopt : std::optional<QueueState>(it->second));
    if (r.status == RunStatus::failed) r.log_tail = tail_lines(folder / kRunLog, options.log_lines);
    st.runs.push_back(std::move(r));
  }
  for (std::size_t i = 0; i < submissions.size(); ++i) {
    const auto& s = submissions[i];
    SubmissionState ss;
    ss.number = s.number;
    ss.array_job = s.array_job;
    ss.aggregate_job = s.aggregate_job;
    ss.tasks = s.runs.size();
    ss.submitted = s.submitted;
    ss.aggregate_state = "not in the queue";
    for (const auto& e : queue)
      if (e.job == s.aggregate_job)
        ss.aggregate_state =
            e.state + (e.reason.empty() || e.reason == "None" ? "" : " (" + e.reason + ")");
    if (ss.aggregate_state == "not in the queue" && options.query_slurm && st.queue_error.empty() &&
        i + 1 == submissions.size() && !s.aggregate_job.empty()) {
      if (const auto state = finished_job_state(s.aggregate_job); !state.empty())
        ss.aggregate_state = state;
    }
    st.submissions.push_back(ss);
  }
  const auto summary = analysis_dir(sweep_dir) / "summary.json";
  std::error_code ec;
  st.analysis_written = fs::exists(summary, ec);
  if (st.analysis_written) st.analysis_time = mtime_utc(summary);
  return st;
}

std::string status_text(const SweepStatus& st, std::size_t list) {
  std::ostringstream o;
  o << "sweep " << st.name << " in " << st.dir.string() << ": " << st.runs.size()
    << " runs: " << st.count(RunStatus::done) << " done, " << st.count(RunStatus::running)
    << " running, " << st.count(RunStatus::queued) << " queued, " << st.count(RunStatus::failed)
    << " failed, " << st.count(RunStatus::pending) << " pending\n";
  for (const RunStatus s :
       {RunStatus::failed, RunStatus::running, RunStatus::queued, RunStatus::pending}) {
    const std::size_t n = st.count(s);
    if (n == 0) continue;
    o << "\n" << to_string(s) << " (" << n << "):\n";
    std::size_t shown = 0;
    for (const auto& r : st.runs) {
      if (r.status != s) continue;
      if (list != 0 && shown == list) {
        o << "  ... and " << n - shown << " more (sweep status --all)\n";
        break;
      }
      ++shown;
      o << "  " << r.run->name << ": " << r.reason << "\n";
      if (s == RunStatus::failed) {
        o << "    log: " << (run_dir(st.dir, *r.run) / kRunLog).string() << "\n";
        for (const auto& line : r.log_tail) o << "    | " << line << "\n";
      }
    }
  }
  // Done, but short of its episodes: worth seeing without --all.
  std::size_t budgeted = 0;
  for (const auto& r : st.runs)
    budgeted += r.status == RunStatus::done && r.folder.stopped_at_budget;
  if (budgeted > 0) {
    o << "\ndone at the time budget (" << budgeted << "):\n";
    std::size_t shown = 0;
    for (const auto& r : st.runs) {
      if (r.status != RunStatus::done || !r.folder.stopped_at_budget) continue;
      if (list != 0 && shown == list) {
        o << "  ... and " << budgeted - shown << " more (sweep status --all)\n";
        break;
      }
      ++shown;
      o << "  " << r.run->name << ": " << r.reason << "\n";
    }
  }
  if (!st.queue_error.empty()) o << "\nSlurm: squeue failed: " << st.queue_error << "\n";
  for (const auto& s : st.submissions) {
    o << "\nSlurm submission " << s.number << " (" << s.submitted << "): array job " << s.array_job
      << " (" << s.tasks << " tasks), aggregation job " << s.aggregate_job << ": "
      << s.aggregate_state;
  }
  if (!st.submissions.empty()) o << "\n";
  o << "\nanalysis: "
    << (st.analysis_written
            ? (analysis_dir(st.dir).string() + " (written " + st.analysis_time + ")")
            : std::string("not written yet"))
    << "\n";
  return o.str();
}

json status_json(const SweepStatus& st) {
  json counts = json::object();
  for (const RunStatus s : {RunStatus::done, RunStatus::running, RunStatus::queued,
                            RunStatus::failed, RunStatus::pending})
    counts[std::string(to_string(s))] = st.count(s);
  json runs = json::array();
  for (const auto& r : st.runs) {
    json j = {{"name", r.run->name},
              {"status", to_string(r.status)},
              {"reason", r.reason},
              {"episodes_done", r.folder.episodes_done},
              {"episodes", r.run->episodes}};
    if (r.run->time_budget_seconds > 0) j["time_budget_seconds"] = r.run->time_budget_seconds;
    if (r.folder.stopped_at_budget) j["stopped_at_budget"] = true;
    if (r.folder.training_seconds > 0) j["training_seconds"] = r.folder.training_seconds;
    if (r.queue) j["slurm_task"] = r.queue->task_id;
    if (r.status == RunStatus::failed) j["log_tail"] = r.log_tail;
    runs.push_back(std::move(j));
  }
  json subs = json::array();
  for (const auto& s : st.submissions)
    subs.push_back({{"number", s.number},
                    {"array_job", s.array_job},
                    {"aggregate_job", s.aggregate_job},
                    {"tasks", s.tasks},
                    {"submitted", s.submitted},
                    {"aggregate_state", s.aggregate_state}});
  json j = {{"dir", st.dir.string()},
            {"name", st.name},
            {"runs_total", st.runs.size()},
            {"counts", counts},
            {"runs", runs},
            {"submissions", subs},
            {"analysis_written", st.analysis_written}};
  if (!st.queue_error.empty()) j["queue_error"] = st.queue_error;
  return j;
}

}  // namespace fisherkit::sweep
