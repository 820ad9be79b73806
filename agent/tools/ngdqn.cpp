// ngdqn: train NGDQN or the DQN baselines from the command line (see the README, "Training").
//
//   ngdqn train --preset P --env ID [--episodes E] [--seed S] --out DIR [--set key=value]...
//               [--log-fisher FILE.h5 [--log-every K] [--log-episodes E]] [--checkpoint-every N]
//               [--time-budget T]
//   ngdqn train --resume DIR [--time-budget T]
//   ngdqn presets
//   ngdqn config --preset P --env ID [--set key=value]...
//   ngdqn time-updates [--env ID] [--episodes E] [--seed S]
//
// Exit status: 0 done, 1 training fault (non-finite values; everything written so far stays
// readable), 2 bad input (reported before anything runs).

#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/episode_log.hpp"
#include "fisherkit/agent/fisher_log_recorder.hpp"
#include "fisherkit/agent/progress.hpp"
#include "fisherkit/agent/run_summary.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/cli/checks.hpp"
#include "fisherkit/fisher/build_json.hpp"
#include "fisherkit/fisher/gemm_backend.hpp"
#include "fisherkit/solvers/field_table_json.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace cli = fisherkit::cli;
using namespace fisherkit::agent;

namespace {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Options of a run folder that are not part of the training configuration (kept in run.json so
// --resume continues with the same logging and checkpointing).
struct RunOptions {
  std::string log_fisher;
  std::int64_t log_every = 1;
  std::int64_t log_episodes = -1;
  std::int64_t checkpoint_every = 0;
  double time_budget_seconds = 0;

  static constexpr auto fields() {
    using fisherkit::solvers::at_least, fisherkit::solvers::field;
    return std::tuple{
        field("log_fisher", &RunOptions::log_fisher, "HDF5 file of Fisher snapshots (\"\": none)"),
        field("log_every", &RunOptions::log_every, at_least(1), "log every K-th update"),
        field("log_episodes", &RunOptions::log_episodes, at_least(-1),
              "log only the first E episodes (-1: all)"),
        field("checkpoint_every", &RunOptions::checkpoint_every, at_least(0),
              "save checkpoint.bin every N episodes (0: never)"),
        field("time_budget_seconds", &RunOptions::time_budget_seconds, at_least(0.0),
              "stop at the first episode end once the run's training time (across resumes) "
              "reaches this many seconds (0: no budget)")};
  }
};

// run.json: the options, and the build that trained (a resume by another build continues with
// other numbers; a folder from before the key has none).
nlohmann::json to_json(const RunOptions& r) {
  nlohmann::json j = nlohmann::json::object();
  fisherkit::solvers::fields_to_json(r, j);
  j["build"] = fisherkit::fisher::build_json();
  return j;
}

RunOptions run_options_from(const nlohmann::json& j) {
  if (!j.is_object()) throw BadInput("run.json must hold a JSON object");
  for (const auto& [key, value] : j.items())
    if (!fisherkit::solvers::has_field<RunOptions>(key) && key != "build")
      throw BadInput("run.json: unknown key '" + key + "'");
  RunOptions r;
  try {
    // A folder from before the budget existed ran without one.
    nlohmann::json with_defaults = j;
    if (!with_defaults.contains("time_budget_seconds")) with_defaults["time_budget_seconds"] = 0.0;
    fisherkit::solvers::fields_from_json(with_defaults, r);
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("run.json: ") + e.what());
  }
  return r;  // ranges: check_run_options, in the words of the options that set them
}

// Not an error: resuming on another machine or build is legitimate, but the episodes after the
// checkpoint will not be the ones an uninterrupted run would have given.
void warn_if_other_build(const fs::path& run_json, const nlohmann::json& recorded) {
  const nlohmann::json current = fisherkit::fisher::build_json();
  if (!recorded.contains("build") || recorded["build"] == current) return;
  std::fprintf(stderr,
               "ngdqn: warning: %s was written by another build (%s; this one: %s): the resumed "
               "episodes will differ from an uninterrupted run's\n",
               run_json.string().c_str(), recorded["build"].dump().c_str(), current.dump().c_str());
}

void check_run_options(const RunOptions& run) {
  if (run.log_every < 1) throw BadInput("--log-every must be >= 1");
  if (run.log_episodes < -1 || run.log_episodes == 0) throw BadInput("--log-episodes must be >= 1");
  if (run.checkpoint_every < 0) throw BadInput("--checkpoint-every must be >= 0");
  if (!std::isfinite(run.time_budget_seconds) || run.time_budget_seconds < 0)
    throw BadInput("--time-budget must be a finite duration >= 0");
}

// "21600", "21600s", "360m", "6h", "1.5h": seconds. Anything else (a negative or non-finite
// number, another unit, trailing text) is bad input.
double parse_duration(const std::string& text) {
  const auto bad = [&] {
    return BadInput("--time-budget " + text +
                    ": expected a duration >= 0 such as 21600, 90s, 360m or 6h");
  };
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw bad();
  }
  const std::string unit = text.substr(used);
  double scale = 0;
  if (unit.empty() || unit == "s")
    scale = 1;
  else if (unit == "m")
    scale = 60;
  else if (unit == "h")
    scale = 3600;
  else
    throw bad();
  if (!std::isfinite(value) || value < 0) throw bad();
  return value * scale;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw BadInput("cannot read " + p.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw BadInput(p.string() + ": " + e.what());
  }
}

int progress_mode(const std::string& m) {
  if (m == "auto") return -1;
  if (m == "plain") return 0;
  if (m == "bar") return 1;
  return -2;  // none
}

std::string fmt(double v, const char* f = "%.1f") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Runs (or continues) the training of a run folder. Returns the exit status.
int train_folder(const fs::path& dir, const Config& config, const RunOptions& run, bool resume,
                 const std::string& progress) {
  Trainer trainer(config);
  const fs::path checkpoint = dir / "checkpoint.bin";
  // Everything a resume reads is checked before the first file of the folder is rewritten.
  if (resume && fs::exists(checkpoint)) {
    try {
      trainer.load_checkpoint(checkpoint.string());
    } catch (const std::runtime_error& e) {
      throw BadInput(e.what());  // names the checkpoint
    }
  }
  if (resume && !run.log_fisher.empty() && fs::exists(run.log_fisher)) {
    try {
      const fisherkit::fisher::FisherLogReader log(run.log_fisher);
      if (log.network().spec().layers != trainer.network().spec().layers ||
          log.network().spec().activation != trainer.network().spec().activation)
        throw BadInput(run.log_fisher + ": the Fisher log's network is not this run's");
      for (std::int64_t i = 0; i < log.count(); ++i) (void)log.read(i);
    } catch (const fisherkit::fisher::FisherLogError& e) {
      throw BadInput(e.what());
    }
  }

  if (!resume) {
    write_json_file((dir / "config.json").string(), to_json(config));
    write_json_file((dir / "run.json").string(), to_json(run));
  }
  // On resume the rows after the checkpoint came from the killed session: rewrite from the state.
  EpisodeCsvWriter csv((dir / "episodes.csv").string(), trainer.history());

  std::optional<FisherLogRecorder> recorder;
  if (!run.log_fisher.empty()) {
    recorder.emplace(run.log_fisher, trainer, FisherLogSchedule{run.log_every, run.log_episodes},
                     resume ? trainer.updates() : -1);
    trainer.set_update_observer([&recorder](const UpdateView& v) { (*recorder)(v); });
  }

  const int mode = progress_mode(progress);
  std::optional<ProgressReporter> bar;
  if (mode != -2) {
    ProgressOptions po;
    po.label = config.preset + " " + config.env;
    po.terminal = mode;
    bar.emplace(config.episodes, po);
  }
  auto status_text = [&](const EpisodeRecord& r) {
    const auto best = trainer.best_100();
    return "ep " + std::to_string(r.episode) + " return " + fmt(r.ret) + " best100 " +
           (best ? fmt(*best, "%.2f") : std::string("-")) + " eps " + fmt(r.epsilon, "%.3f");
  };
  trainer.set_episode_observer([&](const EpisodeRecord& r) {
    csv.append(r);
    if (run.checkpoint_every > 0 && (r.episode + 1) % run.checkpoint_every == 0)
      trainer.save_checkpoint(checkpoint.string());
    if (bar) bar->update(r.episode + 1, status_text(r));
  });

  const fs::path summary = dir / "summary.json";
  // The budget counts the run's own training time: the wall clock restored from the checkpoint
  // plus this session's, so a run resumed after a kill gets what is left of it.
  const double budget = run.time_budget_seconds;
  const auto over_budget = [&] { return budget > 0 && trainer.wall_seconds() >= budget; };
  try {
    while (trainer.episodes_done() < config.episodes && !over_budget()) {
      trainer.run_episode();
      // A summary that is never more than a checkpoint interval stale, for runs that get killed.
      if (run.checkpoint_every > 0 && trainer.episodes_done() % run.checkpoint_every == 0)
        write_json_file(summary.string(), run_summary(trainer, "running"));
    }
  } catch (const TrainingFault& f) {
    if (bar && !trainer.history().empty()) bar->finish(status_text(trainer.history().back()));
    if (recorder) recorder->close();
    write_json_file(summary.string(), run_summary(trainer, "fault", f.what()));
    std::fprintf(stderr, "ngdqn: training stopped: %s\n", f.what());
    return 1;
  }
  if (recorder) recorder->close();
  if (bar && !trainer.history().empty()) bar->finish(status_text(trainer.history().back()));
  const bool stopped = trainer.episodes_done() < config.episodes;
  // Saved at the stop, so `--resume DIR --time-budget LONGER` continues from exactly here.
  if (stopped && run.checkpoint_every > 0) trainer.save_checkpoint(checkpoint.string());
  const auto s = stopped ? run_summary(trainer, "time_budget",
                                       "stopped at the time budget of " + fmt(budget, "%g") +
                                           " s after " + std::to_string(trainer.episodes_done()) +
                                           " of " + std::to_string(config.episodes) + " episodes")
                         : run_summary(trainer, "completed");
  write_json_file(summary.string(), s);
  if (stopped) std::fprintf(stderr, "ngdqn: %s\n", s["message"].get<std::string>().c_str());
  std::fprintf(stderr, "ngdqn: %lld episodes, %lld steps, best 100-episode average %s, %.1f s\n",
               static_cast<long long>(trainer.episodes_done()),
               static_cast<long long>(trainer.total_steps()),
               s["best_100_episode_average"].dump().c_str(), trainer.wall_seconds());
  return 0;
}

Config resolve(const std::string& preset, const std::string& env,
               const std::optional<std::int64_t>& episodes,
               const std::optional<std::uint64_t>& seed,
               const std::vector<std::string>& overrides) {
  Config c = make_preset(preset, env);
  if (episodes) c.episodes = static_cast<int>(*episodes);
  if (seed) c.seed = *seed;
  for (const auto& o : overrides) apply_override(c, o);
  validate(c);
  return c;
}

// Times NG and Adam updates in one process, on the same environment and batch size: each preset
// trains for `episodes` episodes and reports the mean wall time of its updates (sample, targets,
// gradient, solve or Adam step, parameter step).
int time_updates(const std::string& env, int episodes, std::uint64_t seed) {
  nlohmann::json out;
  for (const char* preset : {"ngdqn-minresqlp", "ngdqn-cg", "dqn-target"}) {
    Config c = make_preset(preset, env);
    c.seed = seed;
    c.episodes = episodes;
    c.learning_starts = c.batch_size;  // both start updating as soon as a batch is stored
    Trainer t(c);
    t.run(episodes);
    const auto timing = t.timing();
    out[preset] = {{"updates", timing.updates},
                   {"mean_update_seconds", timing.mean_update_seconds},
                   {"mean_solve_seconds", timing.mean_solve_seconds},
                   {"mean_solver_iterations", timing.mean_solver_iterations},
                   {"batch_size", c.batch_size}};
  }
  const double adam = out["dqn-target"]["mean_update_seconds"].get<double>();
  for (const char* preset : {"ngdqn-minresqlp", "ngdqn-cg"})
    out["ratio_" + std::string(preset) + "_over_adam"] =
        out[preset]["mean_update_seconds"].get<double>() / adam;
  std::cout << out.dump(2) << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ngdqn: Natural Gradient Deep Q-learning and the DQN baselines"};
  app.require_subcommand(1);

  auto* train = app.add_subcommand("train", "train into a run folder (or --resume one)");
  std::string preset, env, out, resume, progress = "auto";
  std::int64_t episodes_value = 0;
  std::uint64_t seed_value = 0;
  std::optional<std::int64_t> episodes;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  RunOptions run;
  bool force = false;
  train->add_option("--preset", preset, "ngdqn-minresqlp, ngdqn-cg, dqn, dqn-target");
  train->add_option("--env", env, "CartPole-v0, CartPole-v1, Acrobot-v1, LunarLander-v2");
  auto* episodes_opt =
      train->add_option("--episodes", episodes_value, "episodes to run (default: the preset's)")
          ->check(cli::integer_at_least(1, INT64_MAX));
  auto* seed_opt =
      train->add_option("--seed", seed_value, "run seed (default 0)")->check(cli::seed_integer());
  train->add_option("--out", out, "run folder (created)");
  train->add_option("--set", overrides, "override a config field: key=value (repeatable)");
  train->add_option("--log-fisher", run.log_fisher, "record Fisher snapshots to this HDF5 file");
  train->add_option("--log-every", run.log_every, "log every K-th update (default 1)")
      ->check(cli::integer_at_least(1, INT64_MAX));
  train
      ->add_option("--log-episodes", run.log_episodes,
                   "log only the first E episodes (default all)")
      ->check(cli::integer_at_least(1, INT64_MAX));
  train
      ->add_option("--checkpoint-every", run.checkpoint_every,
                   "save DIR/checkpoint.bin every N episodes (default 0: never)")
      ->check(cli::integer_at_least(0, INT64_MAX));
  std::string time_budget;
  train->add_option("--time-budget", time_budget,
                    "stop at the first episode end after this much training time, counted across "
                    "resumes: 21600, 90s, 360m, 6h (0 or default: none; with --resume: the "
                    "recorded one, or this new one)");
  train->add_option("--resume", resume, "continue the run in this folder from its last checkpoint");
  train->add_option("--progress", progress, "auto, bar, plain or none (default auto)");
  train->add_flag("--force", force, "write into a folder that already holds a run");

  auto* presets = app.add_subcommand("presets", "list the presets and their environments");
  auto* show = app.add_subcommand("config", "print the resolved configuration as JSON");
  std::string show_preset, show_env;
  std::vector<std::string> show_overrides;
  std::int64_t show_episodes_value = 0;
  std::uint64_t show_seed_value = 0;
  show->add_option("--preset", show_preset);
  show->add_option("--env", show_env);
  auto* show_episodes_opt = show->add_option("--episodes", show_episodes_value)
                                ->check(cli::integer_at_least(1, INT64_MAX));
  auto* show_seed_opt = show->add_option("--seed", show_seed_value)->check(cli::seed_integer());
  show->add_option("--set", show_overrides);
  bool show_fields = false;
  show->add_flag("--fields", show_fields,
                 "list every field with its default, range and meaning instead");

  auto* timer = app.add_subcommand("time-updates",
                                   "time NG (MINRES-QLP, CG) and Adam updates in one process");
  std::string time_env = "CartPole-v0";
  int time_episodes = 30;
  std::uint64_t time_seed = 1;
  timer->add_option("--env", time_env);
  timer->add_option("--episodes", time_episodes)->check(cli::integer_at_least(1));
  timer->add_option("--seed", time_seed)->check(cli::seed_integer());

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "ngdqn: %s\n", e.what());
    return 2;
  }
  if (episodes_opt->count() > 0) episodes = episodes_value;
  if (seed_opt->count() > 0) seed = seed_value;
  std::optional<std::int64_t> show_episodes;
  std::optional<std::uint64_t> show_seed;
  if (show_episodes_opt->count() > 0) show_episodes = show_episodes_value;
  if (show_seed_opt->count() > 0) show_seed = show_seed_value;

  try {
    if (presets->parsed()) {
      for (const auto& p : preset_names()) {
        std::printf("%s:", p.c_str());
        for (const auto& e : preset_envs()) std::printf(" %s", e.c_str());
        std::printf("\n");
      }
      return 0;
    }
    if (show->parsed()) {
      if (show_fields) {
        std::cout << describe_config_fields();
        return 0;
      }
      if (show_preset.empty() || show_env.empty())
        throw BadInput("config needs --preset and --env (or --fields)");
      std::cout << to_json(resolve(show_preset, show_env, show_episodes, show_seed, show_overrides))
                       .dump(2)
                << '\n';
      return 0;
    }
    if (timer->parsed()) {
      return time_updates(time_env, time_episodes, time_seed);
    }

    // train
    (void)fisherkit::fisher::gemm_backend();  // a bad FISHERKIT_GEMM, refused before any file
    if (progress_mode(progress) == -2 && progress != "none")
      throw BadInput("--progress must be auto, bar, plain or none");
    std::optional<double> budget;
    if (!time_budget.empty()) budget = parse_duration(time_budget);
    if (!resume.empty()) {
      if (!preset.empty() || !env.empty() || episodes || seed || !overrides.empty() || !out.empty())
        throw BadInput(
            "--resume takes the configuration from the run folder: give no --preset, "
            "--env, --episodes, --seed, --set or --out");
      const fs::path dir(resume);
      if (!fs::exists(dir / "config.json")) throw BadInput(dir.string() + " holds no config.json");
      Config c;
      RunOptions r;
      nlohmann::json recorded;
      try {
        c = config_from_json(read_json(dir / "config.json"));
        recorded = read_json(dir / "run.json");
        r = run_options_from(recorded);
        warn_if_other_build(dir / "run.json", recorded);
      } catch (const nlohmann::json::exception& e) {
        throw BadInput(dir.string() + ": " + e.what());
      }
      if (budget) r.time_budget_seconds = *budget;
      check_run_options(r);
      if (budget) {  // the new budget, and the build that started the run kept as it was
        recorded["time_budget_seconds"] = r.time_budget_seconds;
        write_json_file((dir / "run.json").string(), recorded);
      }
      return train_folder(dir, c, r, true, progress);
    }
    if (preset.empty()) throw BadInput("train needs --preset (or --resume DIR)");
    if (env.empty()) throw BadInput("train needs --env");
    if (out.empty()) throw BadInput("train needs --out DIR");
    if (budget) run.time_budget_seconds = *budget;
    check_run_options(run);
    if (!run.log_fisher.empty() && !fs::is_directory(fs::absolute(run.log_fisher).parent_path()))
      throw BadInput("--log-fisher " + run.log_fisher + ": no such folder");
    const Config config = resolve(preset, env, episodes, seed, overrides);
    if (!run.log_fisher.empty() && config.algorithm != Algorithm::ngdqn)
      throw BadInput("--log-fisher records natural-gradient solves: it needs an ngdqn preset");
    { Trainer probe(config); }  // unknown or unsuitable environment: fail before writing anything
    const fs::path dir(out);
    if (fs::exists(dir / "episodes.csv") && !force)
      throw BadInput(dir.string() + " already holds a run (use --force to overwrite, or --resume)");
    fs::create_directories(dir);
    fs::remove(dir / "checkpoint.bin");
    if (!run.log_fisher.empty()) run.log_fisher = fs::absolute(run.log_fisher).string();
    return train_folder(dir, config, run, false, progress);
  } catch (const BadInput& e) {
    std::fprintf(stderr, "ngdqn: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ngdqn: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ngdqn: error: %s\n", e.what());
    return 1;
  }
}
