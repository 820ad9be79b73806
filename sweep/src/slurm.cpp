#include "fisherkit/sweep/slurm.hpp"

#include "fisherkit/sweep/process.hpp"

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <ostream>
#include <sstream>

namespace fisherkit::sweep {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && (s[b] == ' ' || s[b] == '\n')) ++b;
  return s.substr(b);
}

// Slurm job names: keep them short and plain.
std::string job_name_of(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '.' || c == '_' || c == '-';
    out += plain ? c : '_';
  }
  return out.substr(0, 64);
}

std::string user_name() {
  if (const passwd* pw = ::getpwuid(::getuid())) return pw->pw_name;
  return std::to_string(::getuid());
}

std::string sbatch_command(const std::vector<std::string>& args, const fs::path& script) {
  std::string s = "sbatch";
  for (const auto& a : args) {
    s += ' ';
    s += shell_quote(a);
  }
  s += ' ';
  s += shell_quote(script.string());
  return s;
}

}  // namespace

std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           std::string_view("._+-=/:,%@").find(c) != std::string_view::npos;
  });
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

SubmissionScripts make_submission(const Plan& plan, const std::vector<const PlannedRun*>& runs,
                                  const fs::path& sweep_dir, int number,
                                  const SlurmOptions& options, const fs::path& sweep_exe,
                                  const fs::path& analyze_exe) {
  SubmissionScripts s;
  s.number = number;
  s.folder = slurm_dir(sweep_dir) / ("submit-" + std::to_string(number));
  for (const auto* r : runs) s.runs.push_back(r->name);
  const std::string job = options.job_name.empty() ? "sweep-" + job_name_of(plan.spec.name)
                                                   : job_name_of(options.job_name);
  const auto common = [&](std::ostringstream& o) {
    if (!options.partition.empty()) o << "#SBATCH --partition=" << options.partition << "\n";
    if (!options.time.empty()) o << "#SBATCH --time=" << options.time << "\n";
    for (const auto& a : options.sbatch_args) o << "#SBATCH " << a << "\n";
  };
  const std::string n = std::to_string(runs.size());
  const std::string logs = (s.folder / "logs").string();

  std::ostringstream a;
  a << "#!/bin/bash\n"
    << "# sweep " << plan.spec.name << ", Slurm submission " << number << ": " << n
    << " runs, one per array task (written by `sweep submit`).\n"
    << "# Task i runs runs[i] with `sweep task`: it starts the run, or resumes it from its\n"
    << "# checkpoint, in " << runs_dir(sweep_dir).string() << "/NAME/ and appends ngdqn's output\n"
    << "# to NAME/ngdqn.log. See `sweep status " << sweep_dir.string() << "`.\n"
    << "#SBATCH --job-name=" << job << "\n"
    << "#SBATCH --array=0-" << runs.size() - 1
    << (options.max_parallel > 0 ? "%" + std::to_string(options.max_parallel) : "") << "\n"
    << "#SBATCH --output=" << logs << "/%A_%a.out\n"
    << "#SBATCH --cpus-per-task=" << options.cpus_per_task << "\n";
  if (!options.mem.empty()) a << "#SBATCH --mem=" << options.mem << "\n";
  common(a);
  a << "set -euo pipefail\nruns=(\n";
  for (const auto* r : runs) a << "  " << shell_quote(r->name) << "\n";
  a << ")\n"
    << "exec " << shell_quote(sweep_exe.string()) << " task "
    << shell_quote((s.folder / "spec.json").string()) << " --out "
    << shell_quote(sweep_dir.string()) << " --run \"${runs[$SLURM_ARRAY_TASK_ID]}\"\n";
  s.array_script = a.str();

  std::ostringstream g;
  g << "#!/bin/bash\n"
    << "# sweep " << plan.spec.name << ", Slurm submission " << number
    << ": the aggregation, submitted with --dependency=afterok on the job array\n"
    << "# (written by `sweep submit`): `analyze runs` over every run folder of the sweep.\n"
    << "#SBATCH --job-name=" << job << "-analysis\n"
    << "#SBATCH --output=" << logs << "/aggregate_%j.out\n"
    << "#SBATCH --cpus-per-task=1\n";
  common(g);
  g << "set -euo pipefail\n"
    << "exec " << shell_quote(analyze_exe.string()) << " runs " << shell_quote(sweep_dir.string())
    << " --out " << shell_quote(analysis_dir(sweep_dir).string())
    << (plan.spec.paper_reference ? " --paper-reference" : "") << "\n";
  s.aggregate_script = g.str();
  s.array_sbatch = {"--parsable"};
  s.aggregate_sbatch = {"--parsable", "--kill-on-invalid-dep=yes"};
  return s;
}

std::vector<RecordedSubmission> read_submissions(const fs::path& sweep_dir) {
  std::vector<RecordedSubmission> out;
  std::ifstream in(slurm_dir(sweep_dir) / "jobs.json");
  if (!in) return out;
  try {
    const json j = json::parse(in);
    for (const auto& s : j.at("submissions")) {
      RecordedSubmission r;
      r.number = s.at("number").get<int>();
      r.array_job = s.at("array_job").get<std::string>();
      r.aggregate_job = s.at("aggregate_job").get<std::string>();
      r.runs = s.at("runs").get<std::vector<std::string>>();
      r.submitted = s.at("submitted").get<std::string>();
      out.push_back(std::move(r));
    }
  } catch (const json::exception& e) {
    throw std::runtime_error((slurm_dir(sweep_dir) / "jobs.json").string() +
                             ": malformed: " + e.what());
  }
  return out;
}

void write_submissions(const fs::path& sweep_dir, const std::vector<RecordedSubmission>& subs) {
  json list = json::array();
  for (const auto& s : subs)
    list.push_back({{"number", s.number},
                    {"array_job", s.array_job},
                    {"aggregate_job", s.aggregate_job},
                    {"runs", s.runs},
                    {"submitted", s.submitted}});
  write_file_atomically(slurm_dir(sweep_dir) / "jobs.json",
                        json{{"submissions", list}}.dump(2) + "\n");
}

std::vector<QueueEntry> parse_squeue(const std::string& text) {
  std::vector<QueueEntry> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line = trim(line);
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::size_t start = 0;
    for (int i = 0; i < 3; ++i) {
      const auto bar = line.find('|', start);
      if (bar == std::string::npos) break;
      f.push_back(line.substr(start, bar - start));
      start = bar + 1;
    }
    if (f.size() < 3) continue;
    out.push_back({trim(f[0]), trim(f[1]), trim(f[2]), trim(line.substr(start))});
  }
  return out;
}

std::vector<QueueEntry> query_queue() {
  const auto c = capture("squeue", {"-h", "-r", "-u", user_name(), "-o", "%F|%K|%T|%r"});
  if (!c.started) throw std::runtime_error("squeue is not on PATH");
  if (!c.exit.ok())
    throw std::runtime_error("squeue ended with " + c.exit.describe() + ": " + trim(c.err));
  return parse_squeue(c.out);
}

std::string finished_job_state(const std::string& job) {
  const auto c = capture("scontrol", {"-o", "show", "job", job});
  if (!c.started || !c.exit.ok()) return "";
  const auto field = [&](const std::string& key) {
    const auto at = c.out.find(" " + key + "=");
    if (at == std::string::npos) return std::string();
    const auto from = at + key.size() + 2;
    const auto end = c.out.find_first_of(" \n", from);
    return c.out.substr(from, end == std::string::npos ? std::string::npos : end - from);
  };
  const std::string state = field("JobState");
  const std::string reason = field("Reason");
  if (state.empty()) return "";
  return state + (reason.empty() || reason == "None" ? "" : " (" + reason + ")");
}

std::string parse_sbatch_id(const std::string& out) {
  std::string id = trim(out);
  if (const auto nl = id.rfind('\n'); nl != std::string::npos) id = id.substr(nl + 1);
  if (const auto semi = id.find(';'); semi != std::string::npos) id = id.substr(0, semi);
  if (id.empty() || !std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return "";
  return id;
}

std::map<std::string, QueueState> queue_by_run(const std::vector<RecordedSubmission>& submissions,
                                               const std::vector<QueueEntry>& queue) {
  std::map<std::string, QueueState> out;
  for (const auto& s : submissions) {
    for (const auto& e : queue) {
      if (e.job != s.array_job) continue;
      std::size_t used = 0;
      long task = -1;
      try {
        task = std::stol(e.task, &used);
      } catch (const std::exception&) {
        continue;
      }
      if (used != e.task.size() || task < 0 || static_cast<std::size_t>(task) >= s.runs.size())
        continue;
      out[s.runs[static_cast<std::size_t>(task)]] = {e.state, e.reason, e.job + "_" + e.task};
    }
  }
  return out;
}

SubmitResult submit(const Plan& plan, const std::vector<const PlannedRun*>& selected,
                    const fs::path& sweep_dir, const SlurmOptions& options, bool dry_run,
                    std::ostream& out) {
  auto submissions = read_submissions(sweep_dir);
  std::vector<QueueEntry> queue;
  if (!submissions.empty()) {
    try {
      queue = query_queue();
    } catch (const std::exception& e) {
      if (!dry_run) return {1, std::string("cannot tell which runs are still queued: ") + e.what()};
      out << "# (squeue failed: " << e.what() << "; every run not done is listed)\n";
    }
  }
  const auto by_run = queue_by_run(submissions, queue);
  std::vector<const PlannedRun*> todo;
  std::size_t done = 0, busy = 0;
  for (const auto* r : selected) {
    const auto it = by_run.find(r->name);
    const auto report =
        classify(*r, inspect_run(run_dir(sweep_dir, *r), *r),
                 it == by_run.end() ? std::nullopt : std::optional<QueueState>(it->second));
    if (report.status == RunStatus::done)
      ++done;
    else if (report.status == RunStatus::running || report.status == RunStatus::queued)
      ++busy;
    else
      todo.push_back(r);
  }
  if (todo.empty()) {
    return {0, "nothing to submit: of " + std::to_string(selected.size()) + " runs, " +
                   std::to_string(done) + " are done and " + std::to_string(busy) +
                   " running or queued"};
  }
  int number = 1;
  for (const auto& s : submissions) number = std::max(number, s.number + 1);
  const auto scripts = make_submission(plan, todo, sweep_dir, number, options, self_executable(),
                                       sibling_tool("analyze"));
  const auto array_path = scripts.folder / "array.sh";
  const auto aggregate_path = scripts.folder / "aggregate.sh";
  if (dry_run) {
    auto dependent = scripts.aggregate_sbatch;
    dependent.push_back("--dependency=afterok:ARRAY_JOB");
    out << "# " << array_path.string() << "\n"
        << scripts.array_script << "\n# " << aggregate_path.string() << "\n"
        << scripts.aggregate_script << "\n# submitted with:\n"
        << sbatch_command(scripts.array_sbatch, array_path) << "\n"
        << sbatch_command(dependent, aggregate_path) << "\n";
    return {0, "dry run: " + std::to_string(todo.size()) + " runs would be submitted (" +
                   std::to_string(done) + " done, " + std::to_string(busy) +
                   " running or queued); nothing written"};
  }

  write_plan(plan, sweep_dir);
  fs::create_directories(scripts.folder / "logs");
  write_file_atomically(scripts.folder / "spec.json", plan.spec.source.dump(2) + "\n");
  write_file_atomically(array_path, scripts.array_script);
  write_file_atomically(aggregate_path, scripts.aggregate_script);
  for (const auto& p : {array_path, aggregate_path})
    fs::permissions(p, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);

  auto args = scripts.array_sbatch;
  args.push_back(array_path.string());
  const auto a = capture("sbatch", args);
  if (!a.started)
    return {1, "sbatch is not on PATH (scripts left in " + scripts.folder.string() + ")"};
  const std::string array_job = parse_sbatch_id(a.out);
  if (!a.exit.ok() || array_job.empty())
    return {1, "sbatch " + array_path.string() + " failed (" + a.exit.describe() +
                   "): " + trim(a.err + a.out)};
  RecordedSubmission rec;
  rec.number = number;
  rec.array_job = array_job;
  rec.runs = scripts.runs;
  rec.submitted = utc_now();
  args = scripts.aggregate_sbatch;
  args.push_back("--dependency=afterok:" + array_job);
  args.push_back(aggregate_path.string());
  const auto g = capture("sbatch", args);
  rec.aggregate_job = g.exit.ok() ? parse_sbatch_id(g.out) : "";
  submissions.push_back(rec);
  write_submissions(sweep_dir, submissions);
  out << "submitted " << todo.size() << " runs as array job " << array_job << " (logs in "
      << (scripts.folder / "logs").string() << ")\n";
  if (rec.aggregate_job.empty())
    return {1, "the aggregation job failed to submit (" + g.exit.describe() +
                   "): " + trim(g.err + g.out)};
  out << "aggregation: job " << rec.aggregate_job << " (after every task succeeded) writes "
      << analysis_dir(sweep_dir).string() << "\n";
  return {0, std::to_string(todo.size()) + " runs submitted (" + std::to_string(done) +
                 " were done already, " + std::to_string(busy) + " running or queued)"};
}

}  // namespace fisherkit::sweep
