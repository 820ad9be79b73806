// bench_inversion: the paper's inversion study (§6.2). With no arguments it trains NGDQN on
// CartPole-v0 for 100 episodes (the agent's ngdqn-cg preset: 4-64-2 tanh, batch 128, memory 50,000,
// learning rate 0.01, fixed damping), stepping with CG, and at every update solves the same
// (F + d I) x = g with every method against the exact reference step; or it does the same on a
// recorded run (--replay FILE.h5). --env runs it on the preset's network for another of the
// paper's environments (Acrobot-v1's 6-64-64-3, LunarLander-v2's 8-256-128-4), with that
// environment's default episodes and --every. --damping, --solver-rtol and --maxit take lists:
// every combination (a setting) is compared on the same systems, and a live run steps with the
// first of each. --regime paper runs CartPole-v0's study in the paper's Figure 3 regime
// (bench/regime.hpp: N(0, 1) weights, Krylov methods capped at 4 iterations). Writes
// per_update.csv, eigen.csv, run.json,
// fisher.h5 (live runs) and, through the analysis library, summary.json, summary.md and the
// figures.
//
// Exit status: 0 done, 1 the run failed (training fault, I/O, plotting), 2 bad options or input.

#include <fisherkit/agent/config.hpp>
#include <fisherkit/agent/fisher_log_recorder.hpp>
#include <fisherkit/agent/progress.hpp>
#include <fisherkit/agent/trainer.hpp>
#include <fisherkit/analysis/errors.hpp>
#include <fisherkit/analysis/inversion.hpp>
#include <fisherkit/bench/inversion_study.hpp>
#include <fisherkit/bench/regime.hpp>
#include <fisherkit/bench/replay.hpp>
#include <fisherkit/bench/run_json.hpp>
#include <fisherkit/bench/study_files.hpp>
#include <fisherkit/cli/checks.hpp>
#include <fisherkit/fisher/fisher_log.hpp>
#include <fisherkit/fisher/gemm_backend.hpp>
#include <fisherkit/solvers/blas.hpp>
#include <fisherkit/solvers/method_registry.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using namespace fisherkit;

namespace {

struct Cli {
  std::optional<int> episodes;
  std::optional<std::string> env;
  std::optional<std::string> stepper;
  std::optional<std::string> regime;
  std::optional<std::string> init;
  // The compared settings' axes, as given (comma-separated lists, parsed into `lists`).
  std::optional<std::string> damping;
  std::optional<std::string> solver_rtol;
  std::optional<std::string> maxit;
  bench::RunSettings lists;
  std::optional<std::uint64_t> seed;
  std::string out = "results/inversion";
  std::string replay;
  std::optional<int> every;
  std::optional<int> cross_check_max_params;
  std::optional<int> dense_every_update_max_params;
  std::optional<int> dense_every;
  std::optional<int> dense_max_params;
  std::optional<double> memory_budget_gib;
  bool figures = true;
  std::optional<int> threads;
};

// Each environment's default study. CartPole-v0's is the paper's (100 episodes, every update), and
// CartPole-v1 (the same preset, its episodes as short this early in training) keeps it. Acrobot's
// episodes run to hundreds of steps and LunarLander's network is 80 times CartPole's, so those
// train for fewer episodes and compare fewer updates (--every), so that a default study finishes
// within 15 minutes on this project's 2-core machine under load (bench/README.md gives the times
// measured). At Acrobot the exact p x p methods' O(p^3) solves dominate (on every 10th compared
// update, method_plan.hpp: about a minute per update they run at); at LunarLander the training.
struct StudyDefaults {
  std::string_view env;
  int episodes;
  int every;
};
constexpr StudyDefaults kStudyDefaults[] = {
    {"CartPole-v0", 100, 1},
    {"CartPole-v1", 100, 1},
    {"Acrobot-v1", 10, 100},
    {"LunarLander-v2", 20, 25},
};

const StudyDefaults& study_defaults(std::string_view env) {
  for (const StudyDefaults& d : kStudyDefaults)
    if (d.env == env) return d;
  throw std::invalid_argument("no inversion study defaults for the environment '" +
                              std::string(env) + "'");
}

/// A CLI11 check that the text is a name `parse` accepts (it throws std::invalid_argument
/// naming the accepted ones otherwise).
template <class Parse>
CLI::Validator named(std::string description, Parse parse) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          (void)parse(text);
          return "";
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      std::move(description));
}

/// A CLI11 check of a list setting by the settings table (bench::set_list_setting).
CLI::Validator list_of(std::string_view name) {
  return CLI::Validator(
      [name](std::string& text) -> std::string {
        bench::RunSettings scratch;
        try {
          bench::set_list_setting(scratch, name, text);
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
        return "";
      },
      "LIST");
}

// The lists given on the command line, else `recorded` (a run.json, the preset's values).
void list_settings(const Cli& cli, const bench::RunSettings& recorded, bench::RunSettings& s) {
  s.damping = cli.damping ? cli.lists.damping : recorded.damping;
  s.solver_rtol = cli.solver_rtol ? cli.lists.solver_rtol : recorded.solver_rtol;
  s.maxit = cli.maxit ? cli.lists.maxit : recorded.maxit;
}

/// Bad options or input: reported with exit status 2 before anything is written.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string status_line(const bench::UpdateReport& r) {
  char text[160];
  double cg_angle = std::nan(""), qlp_angle = std::nan("");
  for (const auto& m : r.methods) {
    if (m.setting != 0) continue;
    if (m.method->name == "cg") cg_angle = m.angle_to_exact;
    if (m.method->name == "minres-qlp") qlp_angle = m.angle_to_exact;
  }
  std::snprintf(text, sizeof text, "update %lld  angle cg %.2e qlp %.2e  lmax %.1f",
                static_cast<long long>(r.update), cg_angle, qlp_angle,
                r.eigen.empty() ? std::nan("") : r.eigen.front().lambda_max_exact);
  return text;
}

// The budget settings from the command line, else from `from` (a recorded run, or the defaults).
void budget_settings(const Cli& cli, const bench::RunSettings& from, bench::RunSettings& s) {
  s.cross_check_max_params = cli.cross_check_max_params.value_or(from.cross_check_max_params);
  s.dense_every_update_max_params =
      cli.dense_every_update_max_params.value_or(from.dense_every_update_max_params);
  s.dense_every = cli.dense_every.value_or(from.dense_every);
  s.dense_max_params = cli.dense_max_params.value_or(from.dense_max_params);
  s.memory_budget_gib = cli.memory_budget_gib.value_or(from.memory_budget_gib);
}

// Says on stderr, before the run, what the plan leaves out, so a long run is not a surprise.
void announce(const bench::StudyPlan& plan) {
  for (const bench::MethodPlan& m : plan.methods) {
    if (m.every == 1) continue;
    std::fprintf(stderr, "bench_inversion: %s: %s (%s)\n", std::string(m.method->name).c_str(),
                 m.schedule().c_str(), m.reason.c_str());
  }
  if (plan.cross_check.every != 1) {
    std::fprintf(stderr, "bench_inversion: p x p cross-check of the reference step: %s (%s)\n",
                 plan.cross_check.schedule().c_str(), plan.cross_check.reason.c_str());
  }
}

// --- live training -------------------------------------------------------------------------

// Precedence: the preset, then the regime's settings, then the options given explicitly.
agent::Config live_config(const Cli& cli) {
  const std::string env = cli.env.value_or("CartPole-v0");
  agent::Config c = agent::make_preset("ngdqn-cg", env);
  c.episodes = cli.episodes.value_or(study_defaults(env).episodes);
  const bench::Regime& regime = bench::find_regime(cli.regime.value_or("default"));
  c.init = regime.init;
  if (regime.maxit) c.solver_maxit = *regime.maxit;
  if (cli.init) c.init = fisher::init_from_string(*cli.init);
  if (cli.stepper) c.solver = *cli.stepper;
  // The agent steps with the first setting of the lists.
  if (cli.damping) c.damping = cli.lists.damping.front();
  if (cli.solver_rtol) c.solver_rtol = cli.lists.solver_rtol.front();
  if (cli.maxit) c.solver_maxit = cli.lists.maxit.front();
  if (cli.seed) c.seed = *cli.seed;
  agent::validate(c);
  return c;
}

bench::RunSettings settings_of(const agent::Config& c, const Cli& cli, const fisher::Mlp& net) {
  bench::RunSettings s;
  s.mode = "train";
  s.preset = c.preset;
  s.regime = cli.regime.value_or("default");
  s.env = c.env;
  s.episodes = c.episodes;
  s.stepper = c.solver;
  bench::RunSettings agent;
  agent.damping = {c.damping};
  agent.solver_rtol = {c.solver_rtol};
  agent.maxit = {c.solver_maxit};
  list_settings(cli, agent, s);
  s.seed = c.seed;
  s.every = cli.every.value_or(study_defaults(c.env).every);
  s.layers = net.spec().layers;
  s.activation = std::string(fisher::to_string(net.spec().activation));
  s.init = std::string(fisher::to_string(c.init));
  s.batch_size = c.batch_size;
  s.memory_size = c.memory_size;
  s.learning_rate = c.learning_rate;
  budget_settings(cli, bench::RunSettings{}, s);
  return s;
}

// Each returns the number of updates compared; with none, `why_none` says why in a way that
// points at the option to change.
std::int64_t run_live(const agent::Config& config, const Cli& cli, const fs::path& out,
                      bench::RunSettings& settings, bench::StudyPlan& plan, std::string& why_none) {
  agent::Trainer trainer(config);
  settings = settings_of(config, cli, trainer.network());
  const bench::StudyOptions options = bench::study_options(settings);
  plan =
      bench::plan_study(options, trainer.network().num_params(),
                        static_cast<Eigen::Index>(config.batch_size) * trainer.network().outputs());
  announce(plan);
  bench::write_json_atomically(out / "run.json",
                               bench::run_json(settings, plan, std::nullopt, std::nullopt));

  bench::InversionStudy study(options);
  bench::StudyFiles files(out);
  fisher::FisherLogHeader header;
  header.spec = trainer.network().spec();
  header.beta = config.fisher_beta;
  header.env = config.env;
  header.seed = config.seed;
  fisher::FisherLogWriter log((out / "fisher.h5").string(), header);

  agent::ProgressOptions po;
  po.label = "inversion";
  po.unit = "ep";
  agent::ProgressReporter progress(config.episodes, po);
  std::string last_status = "waiting for the first update";

  trainer.set_update_observer([&](const agent::UpdateView& v) {
    if (v.update % settings.every != 0) return;
    fisher::Snapshot snap;
    agent::fill_snapshot(v, snap);
    log.append(snap);
    // The study reads the snapshot just written, exactly what a replay of fisher.h5 will read.
    const bench::FisherSystem system{v.net,     snap.theta,    snap.states, snap.grad,
                                     v.damping, v.fisher_beta, v.update,    v.episode};
    const bench::UpdateReport report = study.compare(system);
    files.write(report);
    last_status = status_line(report);
  });
  trainer.set_episode_observer(
      [&](const agent::EpisodeRecord&) { progress.update(trainer.episodes_done(), last_status); });
  trainer.run();
  progress.finish(last_status);
  log.close();
  // Update 0 is compared whatever --every is, so no row means no update at all.
  if (files.rows_written() == 0)
    why_none = std::to_string(trainer.episodes_done()) +
               (trainer.episodes_done() == 1 ? " episode made " : " episodes made ") +
               std::to_string(trainer.total_steps()) +
               " steps and the agent made no update: it starts once its replay memory holds "
               "batch_size = " +
               std::to_string(config.batch_size) + " transitions; give more --episodes";
  return files.rows_written();
}

// --- replay --------------------------------------------------------------------------------

// A run.json beside the log (written by the bench_inversion that recorded it) supplies the
// study's settings, so a plain --replay reproduces that run's comparison. A log without one (from
// `ngdqn train --log-fisher`) takes the preset's; a run.json that cannot be read is refused.
std::optional<bench::RunSettings> sibling_run_settings(const fs::path& log) {
  const fs::path p = log.parent_path() / "run.json";
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  std::ifstream in(p);
  if (!in) throw UsageError(p.string() + ": cannot be opened for reading");
  try {
    return bench::run_settings_from_json(nlohmann::json::parse(in));
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(p.string() + ": not valid JSON: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw UsageError(p.string() + ": " + e.what() + " (the settings of the logged run)");
  }
}

std::int64_t run_replay(const Cli& cli, const fs::path& out, bench::RunSettings& settings,
                        bench::StudyPlan& plan, std::string& why_none) {
  std::optional<fisher::FisherLogReader> reader;
  try {
    reader.emplace(cli.replay);
  } catch (const std::exception& e) {
    throw UsageError(std::string("--replay: ") + e.what());
  }
  const std::optional<bench::RunSettings> recorded = sibling_run_settings(cli.replay);
  const fisher::FisherLogHeader& h = reader->header();
  agent::Config preset = agent::make_preset("ngdqn-cg", "CartPole-v0");
  try {
    preset = agent::make_preset("ngdqn-cg", h.env);
  } catch (const std::invalid_argument&) {
    // A log from an environment without presets: the CartPole defaults serve as well.
  }
  settings.mode = "replay";
  settings.replay = fs::absolute(cli.replay).string();
  settings.env = h.env;
  settings.layers = h.spec.layers;
  settings.activation = std::string(fisher::to_string(h.spec.activation));
  bench::RunSettings fallback;  // the log's damping is set below
  fallback.solver_rtol = {preset.solver_rtol};
  fallback.maxit = {preset.solver_maxit};
  list_settings(cli, recorded ? *recorded : fallback, settings);
  settings.seed = cli.seed.value_or(recorded ? recorded->seed : h.seed);
  // The log holds the compared updates only: a replay compares all of them unless told otherwise.
  settings.every = cli.every.value_or(1);
  budget_settings(cli, recorded ? *recorded : bench::RunSettings{}, settings);
  settings.preset = recorded ? recorded->preset : std::string("ngdqn-cg");
  // The regime and init the log was trained with; a log from `ngdqn train` does not say its init.
  settings.regime = recorded ? recorded->regime : std::string("default");
  settings.init = recorded ? recorded->init : std::string("unknown");
  settings.batch_size = recorded ? recorded->batch_size : 0;
  settings.memory_size = recorded ? recorded->memory_size : 0;
  settings.learning_rate = recorded ? recorded->learning_rate : 0.0;
  if (reader->count() > 0) {
    const fisher::Snapshot first = reader->read(0);
    const fisher::Snapshot last = reader->read(reader->count() - 1);
    if (!cli.damping && !recorded) settings.damping = {first.damping};
    settings.stepper = first.solve ? first.solve->solver : std::string("unknown");
    settings.episodes = static_cast<int>(last.episode + 1);
    if (settings.batch_size == 0) settings.batch_size = static_cast<int>(first.states.rows());
  }
  bench::StudyOptions options = bench::study_options(settings);
  // Without a list, a log without its run.json is compared at each snapshot's own d.
  if (!cli.damping && !recorded) options.axes.damping.clear();
  const std::int64_t count = reader->count();
  const Eigen::Index batch = count > 0 ? reader->read(0).states.rows() : settings.batch_size;
  plan = bench::plan_study(options, reader->network().num_params(),
                           batch * reader->network().outputs());
  reader.reset();
  announce(plan);

  bench::write_json_atomically(out / "run.json",
                               bench::run_json(settings, plan, std::nullopt, std::nullopt));
  bench::InversionStudy study(options);
  bench::StudyFiles files(out);
  agent::ProgressOptions po;
  po.label = "replay";
  po.unit = "snap";
  agent::ProgressReporter progress(std::max<std::int64_t>(count, 1), po);
  std::string last_status = "empty log";
  const std::int64_t compared =
      bench::replay_fisher_log(cli.replay, study, files, settings.every,
                               [&](std::int64_t done, std::int64_t, const bench::UpdateReport& r) {
                                 last_status = status_line(r);
                                 progress.update(done, last_status);
                               });
  progress.finish(last_status);
  if (compared == 0) why_none = "the log holds no snapshot";
  return compared;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The paper's inversion study: NGDQN on CartPole-v0 (100 episodes, stepping with CG), and at "
      "every update (F + d I) x = g solved by every registered method against the exact step "
      "(eigendecomposition of the m x m Gram matrix J J^T, cross-checked by the p x p "
      "eigendecomposition of F where p allows), with the largest eigenvalue of F by power "
      "iteration, Lanczos and the paper's Appendix C method. --env runs it on the networks of the "
      "paper's other environments; methods that need a p x p matrix run within a budget.",
      "bench_inversion"};
  Cli cli;
  std::string defaults_text;
  for (const StudyDefaults& d : kStudyDefaults) {
    defaults_text += (defaults_text.empty() ? "" : ", ") + std::string(d.env) + " " +
                     std::to_string(d.episodes) + " and " + std::to_string(d.every);
  }
  auto* episodes =
      app.add_option("--episodes", cli.episodes,
                     "Training episodes (default per environment; episodes and --every: " +
                         defaults_text + ")")
          ->check(cli::integer_at_least(1));
  std::string envs;
  for (const std::string& e : agent::preset_envs()) envs += (envs.empty() ? "" : ", ") + e;
  auto* env = app.add_option("--env", cli.env, "Environment (default CartPole-v0): " + envs);
  auto* stepper =
      app.add_option("--stepper", cli.stepper,
                     "Solver that steps the agent (default cg): " + solvers::method_list());
  auto* regime =
      app.add_option(
             "--regime", cli.regime,
             "A named bundle of settings, recorded in run.json (default: default). Explicit "
             "options (--init, --maxit, --solver-rtol, ...) override it. " +
                 bench::describe_regimes())
          ->check(named(bench::regime_names(), bench::find_regime));
  auto* init = app.add_option("--init", cli.init,
                              "The agent's weight initialisation, biases zero: glorot (Glorot "
                              "uniform) or normal (N(0, 1)) (default: the regime's)")
                   ->check(named("glorot, normal", fisher::init_from_string));
  // The compared settings: every combination of the three lists; the agent steps with the first.
  app.add_option("--damping", cli.damping,
                 "Fixed damping d (default: preset's, 6). --damping, --solver-rtol and --maxit "
                 "take comma-separated lists: every combination is compared on the same systems, "
                 "and the agent steps with the first of each")
      ->check(list_of("damping"));
  app.add_option("--solver-rtol", cli.solver_rtol,
                 "Relative tolerance of the Krylov solvers, live and compared, " +
                     solvers::KrylovSettings::rtol_range.describe() + " (default 1e-4; a list)")
      ->check(list_of("solver_rtol"));
  app.add_option("--maxit", cli.maxit,
                 "Iteration cap of the Krylov solvers (default 50; --regime paper: 4; a list)")
      ->check(list_of("maxit"));
  app.add_option("--seed", cli.seed,
                 "Seed of the run and the estimators' start vectors (default 0)")
      ->check(cli::seed_integer());
  app.add_option("--out", cli.out, "Output folder (default results/inversion)");
  auto* replay = app.add_option("--replay", cli.replay,
                                "Run the comparison on a Fisher log instead of training")
                     ->check(CLI::ExistingFile);
  app.add_option("--every", cli.every,
                 "Compare (and log) every K-th update (default per environment, see --episodes; "
                 "replay: 1)")
      ->check(cli::integer_at_least(1));
  const bench::RunSettings budget_defaults;
  app.add_option("--cross-check-max-params", cli.cross_check_max_params,
                 "Cross-check the reference step with the p x p eigendecomposition of F up to this "
                 "many parameters (default " +
                     std::to_string(budget_defaults.cross_check_max_params) + "; 0: never)")
      ->check(cli::integer_at_least(0));
  app.add_option("--dense-every-above", cli.dense_every_update_max_params,
                 "Above this many parameters, exact methods on a p x p matrix run on every "
                 "--dense-every-th compared update only (default " +
                     std::to_string(budget_defaults.dense_every_update_max_params) + ")")
      ->check(cli::integer_at_least(0));
  app.add_option(
         "--dense-every", cli.dense_every,
         "See --dense-every-above (default " + std::to_string(budget_defaults.dense_every) + ")")
      ->check(cli::integer_at_least(1));
  app.add_option("--dense-max-params", cli.dense_max_params,
                 "Above this many parameters, exact methods on a p x p matrix are skipped "
                 "(default " +
                     std::to_string(budget_defaults.dense_max_params) + ")")
      ->check(cli::integer_at_least(0));
  app.add_option("--memory-budget-gib", cli.memory_budget_gib,
                 "Memory the p x p matrices of one method may take; a method over it is skipped "
                 "(default 0: half of physical memory)")
      ->check(cli::non_negative_number());
  app.add_flag("!--no-figures", cli.figures, "Write the tables but skip gnuplot");
  app.add_option("--threads", cli.threads,
                 "For every method, live and compared (recorded in run.json): " +
                     std::string(solvers::BlasSettings::threads_doc))
      ->check(cli::in_range(solvers::BlasSettings::threads_range));
  // A replay's regime and init are the logged run's (run.json beside the log).
  for (auto* o : {episodes, env, stepper, regime, init}) replay->excludes(o);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "bench_inversion: %s\n%s", e.what(), "Run with --help for the options.\n");
    return 2;
  }

  // Checked by list_of at parsing: these cannot throw.
  if (cli.damping) bench::set_list_setting(cli.lists, "damping", *cli.damping);
  if (cli.solver_rtol) bench::set_list_setting(cli.lists, "solver_rtol", *cli.solver_rtol);
  if (cli.maxit) bench::set_list_setting(cli.lists, "maxit", *cli.maxit);
  if (cli.threads) solvers::set_blas_threads(*cli.threads);
  const fs::path out(cli.out);
  const auto start = std::chrono::steady_clock::now();
  bench::RunSettings settings;
  bench::StudyPlan plan;
  std::int64_t updates = 0;
  std::string why_none;
  try {
    try {
      (void)fisher::gemm_backend();  // a bad FISHERKIT_GEMM is bad input, before any file
      bench::RunSettings budget;
      budget_settings(cli, bench::RunSettings{}, budget);
      (void)bench::study_options(budget);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    std::optional<agent::Config> config;
    if (cli.replay.empty()) {
      try {
        config = live_config(cli);
      } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
      }
    } else {
      try {
        // A bad log is bad input: every snapshot is read before anything is written.
        const fisher::FisherLogReader probe(cli.replay);
        for (std::int64_t i = 0; i < probe.count(); ++i) (void)probe.read(i);
      } catch (const std::exception& e) {
        throw UsageError(std::string("--replay: ") + e.what());
      }
      sibling_run_settings(cli.replay);  // so is a run.json beside it that cannot be read
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw UsageError("--out " + out.string() + ": " + ec.message());
    updates = config ? run_live(*config, cli, out, settings, plan, why_none)
                     : run_replay(cli, out, settings, plan, why_none);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "bench_inversion: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_inversion: %s\n", e.what());
    return 1;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  try {
    bench::write_json_atomically(out / "run.json", bench::run_json(settings, plan, updates, wall));
    if (updates == 0) {
      std::fprintf(stderr,
                   "bench_inversion: no update was compared, so there is nothing to summarise: "
                   "%s (the empty tables and run.json are in %s)\n",
                   why_none.c_str(), out.c_str());
      return 1;
    }
    analysis::InversionOptions ao;
    ao.figures = cli.figures;
    const analysis::InversionReport report = analysis::summarize_inversion(out, ao);
    std::fprintf(stderr, "%s\n", report.markdown.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_inversion: summarising %s failed: %s\n", out.c_str(), e.what());
    return 1;
  }
  std::fprintf(stderr, "bench_inversion: %lld updates compared in %.1f s; results in %s\n",
               static_cast<long long>(updates), wall, out.c_str());
  return 0;
}
