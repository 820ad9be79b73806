// sweep: grids and seed trials of `ngdqn train` runs from a JSON spec (README "Sweeps").
//
//   sweep plan SPEC [--out DIR] [--match REGEX] [--json]      the runs and their folders
//   sweep run SPEC --out DIR [--jobs N] [--match REGEX] [--no-analysis] [--no-figures]
//   sweep submit SPEC --out DIR [--partition P] [--time T] [--mem M] [--cpus-per-task C]
//                [--max-parallel K] [--sbatch-arg ARG]... [--job-name NAME] [--match REGEX]
//                [--dry-run]
//   sweep status DIR [--json] [--lines N] [--all] [--no-slurm]
//   sweep task SPEC --out DIR --run NAME                      one run (a Slurm array task)
//
// Exit status: 0 done; 1 runs failed, or a Slurm command failed; 2 bad input (the spec, the
// options, or a run folder holding another configuration), reported before anything is written;
// 128 + N when stopped by signal N (rerun the same command to continue).

#include "fisherkit/cli/checks.hpp"
#include "fisherkit/sweep/local.hpp"
#include "fisherkit/sweep/plan.hpp"
#include "fisherkit/sweep/process.hpp"
#include "fisherkit/sweep/slurm.hpp"
#include "fisherkit/sweep/spec.hpp"
#include "fisherkit/sweep/status.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace cli = fisherkit::cli;
using namespace fisherkit::sweep;

namespace {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::optional<std::regex> compile(const std::string& match) {
  if (match.empty()) return std::nullopt;
  try {
    return std::regex(match, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw BadInput("--match '" + match + "': not a regular expression (" + e.what() + ")");
  }
}

std::vector<const PlannedRun*> selected(const Plan& plan, const std::string& match) {
  const auto runs = select_runs(plan, compile(match));
  if (runs.empty()) throw BadInput("--match '" + match + "' selects none of the spec's runs");
  return runs;
}

fs::path absolute_dir(const std::string& out) {
  if (out.empty()) throw BadInput("--out DIR is required");
  return fs::absolute(fs::path(out)).lexically_normal();
}

void refuse_conflicts(const fs::path& dir, const std::vector<const PlannedRun*>& runs) {
  const auto conflicts = find_conflicts(dir, runs);
  if (conflicts.empty()) return;
  std::string text;
  for (const auto& c : conflicts) text += (text.empty() ? "" : "\nsweep: ") + c;
  throw BadInput(text);
}

// The spec's plan; every problem names the spec file.
Plan load_plan(const std::string& file) {
  const Spec spec = read_spec(file);
  try {
    return make_plan(spec);
  } catch (const SpecError& e) {
    std::vector<std::string> problems;
    for (auto p : e.problems()) {
      for (auto at = p.find("\n"); at != std::string::npos; at = p.find("\n")) {
        const auto next = p.find_first_not_of(' ', at + 1);
        p.replace(at, (next == std::string::npos ? p.size() : next) - at, " ");
      }
      problems.push_back(file + ": " + p);
    }
    throw SpecError(problems);
  }
}

// Says so when DIR holds the plan of another spec: the new one replaces it (its run folders stay,
// and `analyze runs DIR` still reads them).
void note_replaced_plan(const fs::path& dir, const Plan& plan) {
  std::ifstream in(plan_file(dir));
  if (!in) return;
  try {
    const auto old = nlohmann::json::parse(in);
    if (old.value("spec", nlohmann::json()) != plan.spec.source)
      std::fprintf(stderr,
                   "sweep: note: %s held the plan of another spec (%s); this one replaces it (the "
                   "other's run folders stay)\n",
                   plan_file(dir).c_str(), old.value("name", std::string("?")).c_str());
  } catch (const nlohmann::json::exception&) {
  }
}

fs::path ngdqn_path() {
  const fs::path p = sibling_tool("ngdqn");
  if (!fs::exists(p))
    throw std::runtime_error("cannot find ngdqn beside sweep (looked for " + p.string() + ")");
  return p;
}

int plan_command(const Plan& plan, const std::string& match, const std::string& out, bool json) {
  const auto runs = selected(plan, match);
  const std::optional<fs::path> dir = out.empty() ? std::nullopt : std::optional(absolute_dir(out));
  if (json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto* r : runs) {
      nlohmann::json overrides = nlohmann::json::object();
      for (const auto& o : r->overrides) overrides[o.key] = o.value;
      nlohmann::json j = {{"name", r->name}, {"env", r->env},           {"preset", r->preset},
                          {"seed", r->seed}, {"episodes", r->episodes}, {"overrides", overrides}};
      if (r->time_budget_seconds > 0) j["time_budget_seconds"] = r->time_budget_seconds;
      const fs::path folder = dir ? run_dir(*dir, *r) : fs::path("runs") / r->name;
      j["folder"] = folder.string();
      j["command"] = fresh_arguments(plan, *r, folder);
      if (dir) j["status"] = to_string(classify(*r, inspect_run(folder, *r), std::nullopt).status);
      list.push_back(std::move(j));
    }
    std::cout << nlohmann::json{{"name", plan.spec.name}, {"runs", list}}.dump(2) << "\n";
    return 0;
  }
  std::cout << "sweep " << plan.spec.name << ": " << runs.size() << " runs"
            << (runs.size() != plan.runs.size()
                    ? " (of " + std::to_string(plan.runs.size()) + ", by --match)"
                    : std::string())
            << ", folders under " << (dir ? runs_dir(*dir).string() : std::string("DIR/runs"))
            << "/\n";
  std::size_t width = 0;
  for (const auto* r : runs) width = std::max(width, r->name.size());
  std::size_t i = 0;
  for (const auto* r : runs) {
    std::printf("%5zu  %-*s  %6d episodes", ++i, static_cast<int>(width), r->name.c_str(),
                r->episodes);
    if (r->time_budget_seconds > 0) std::printf(" or %d s", r->time_budget_seconds);
    if (dir) {
      const auto report = classify(*r, inspect_run(run_dir(*dir, *r), *r), std::nullopt);
      std::printf("  %s: %s", std::string(to_string(report.status)).c_str(), report.reason.c_str());
    }
    std::printf("\n");
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sweep: grids and seed trials of ngdqn train runs, on this machine or on Slurm"};
  app.require_subcommand(1);
  std::string spec_file, out, match;

  auto* plan_cmd = app.add_subcommand("plan", "list the runs of a spec and their folders");
  bool plan_json_out = false;
  plan_cmd->add_option("SPEC", spec_file, "the spec (JSON)")->required();
  plan_cmd->add_option("--out", out, "the sweep folder: also show each run's state");
  plan_cmd->add_option("--match", match, "only the runs whose folder name matches (ECMAScript)");
  plan_cmd->add_flag("--json", plan_json_out, "as JSON, with each run's ngdqn arguments");

  auto* run_cmd = app.add_subcommand("run", "run the sweep on this machine, N at a time");
  int jobs = 1;
  bool no_analysis = false, no_figures = false;
  run_cmd->add_option("SPEC", spec_file, "the spec (JSON)")->required();
  run_cmd->add_option("--out", out, "the sweep folder (created)")->required();
  run_cmd->add_option("--jobs", jobs, "runs at a time (default 1)")
      ->check(cli::integer_at_least(1));
  run_cmd->add_option("--match", match, "only the runs whose folder name matches (ECMAScript)");
  run_cmd->add_flag("--no-analysis", no_analysis, "do not write DIR/analysis/ at the end");
  run_cmd->add_flag("--no-figures", no_figures, "the analysis without figures (no gnuplot)");

  auto* submit_cmd = app.add_subcommand("submit", "submit the sweep to Slurm as one job array");
  SlurmOptions slurm;
  bool dry_run = false;
  submit_cmd->add_option("SPEC", spec_file, "the spec (JSON)")->required();
  submit_cmd->add_option("--out", out, "the sweep folder (created; shared with the nodes)")
      ->required();
  submit_cmd->add_option("--partition", slurm.partition, "sbatch --partition");
  submit_cmd->add_option("--time", slurm.time, "sbatch --time of each task (and the aggregation)");
  submit_cmd->add_option("--mem", slurm.mem, "sbatch --mem of each task");
  submit_cmd
      ->add_option("--cpus-per-task", slurm.cpus_per_task, "sbatch --cpus-per-task (default 1)")
      ->check(cli::integer_at_least(1));
  submit_cmd
      ->add_option("--max-parallel", slurm.max_parallel,
                   "at most K tasks at once (--array=...%K; default 0: no limit)")
      ->check(cli::integer_at_least(0));
  submit_cmd->add_option("--sbatch-arg", slurm.sbatch_args,
                         "an extra #SBATCH line of both jobs, e.g. --sbatch-arg=--account=A "
                         "(repeatable)");
  submit_cmd->add_option("--job-name", slurm.job_name, "job name (default sweep-<spec name>)");
  submit_cmd->add_option("--match", match, "only the runs whose folder name matches (ECMAScript)");
  submit_cmd->add_flag("--dry-run", dry_run, "print the scripts and the sbatch commands only");

  auto* status_cmd = app.add_subcommand("status", "done/running/queued/failed/pending runs");
  std::string status_dir;
  bool status_json_out = false, all = false, no_slurm = false;
  std::size_t lines = 5;
  status_cmd->add_option("DIR", status_dir, "the sweep folder")->required();
  status_cmd->add_flag("--json", status_json_out, "as JSON");
  status_cmd->add_option("--lines", lines, "log lines shown per failed run (default 5)")
      ->check(cli::integer_at_least(0));
  status_cmd->add_flag("--all", all, "list every run of each state (default: 20)");
  status_cmd->add_flag("--no-slurm", no_slurm, "do not ask squeue about recorded submissions");

  auto* task_cmd =
      app.add_subcommand("task", "run one run of a spec (what a Slurm array task does)");
  std::string run_name_arg;
  task_cmd->add_option("SPEC", spec_file, "the spec (JSON)")->required();
  task_cmd->add_option("--out", out, "the sweep folder")->required();
  task_cmd->add_option("--run", run_name_arg, "the run's folder name")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "sweep: %s\nRun 'sweep --help' for usage.\n", e.what());
    return 2;
  }

  try {
    if (status_cmd->parsed()) {
      const fs::path dir = absolute_dir(status_dir);
      const Plan plan = read_plan(dir);
      StatusOptions options;
      options.log_lines = lines;
      options.query_slurm = !no_slurm;
      const auto st = sweep_status(dir, plan, options);
      if (status_json_out)
        std::cout << status_json(st).dump(2) << "\n";
      else
        std::cout << status_text(st, all ? 0 : 20);
      return 0;
    }

    const Plan plan = load_plan(spec_file);
    if (plan_cmd->parsed()) return plan_command(plan, match, out, plan_json_out);

    const fs::path dir = absolute_dir(out);
    if (task_cmd->parsed()) {
      const PlannedRun* run = plan.find(run_name_arg);
      if (run == nullptr) throw BadInput("the spec has no run " + run_name_arg);
      refuse_conflicts(dir, {run});
      ExecContext context{dir, ngdqn_path(), ""};
      const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
      const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
      if (job != nullptr && task != nullptr) context.slurm_job = std::string(job) + "_" + task;
      install_stop_handlers();
      return execute_one(plan, *run, context, std::cout);
    }

    const auto runs = selected(plan, match);
    refuse_conflicts(dir, runs);
    if (run_cmd->parsed()) {
      ExecContext context{dir, ngdqn_path(), ""};
      fs::create_directories(dir);
      note_replaced_plan(dir, plan);
      write_plan(plan, dir);
      install_stop_handlers();
      LocalOptions options;
      options.jobs = jobs;
      options.analysis = !no_analysis;
      options.figures = !no_figures;
      return run_local(plan, runs, context, options, std::cerr);
    }
    // submit
    if (!dry_run) note_replaced_plan(dir, plan);
    const auto result = submit(plan, runs, dir, slurm, dry_run, std::cout);
    std::fprintf(stderr, "sweep: %s\n", result.message.c_str());
    return result.exit_code;
  } catch (const SpecError& e) {
    for (const auto& p : e.problems()) std::fprintf(stderr, "sweep: %s\n", p.c_str());
    return 2;
  } catch (const BadInput& e) {
    std::fprintf(stderr, "sweep: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sweep: error: %s\n", e.what());
    return 1;
  }
}
