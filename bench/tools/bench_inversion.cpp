// bench_inversion: the paper's inversion study (§6.2). With no arguments it trains NGDQN on
// CartPole-v0 for 100 episodes (the agent's ngdqn-cg preset: 4-64-2 tanh, batch 128, memory 50,000,
// learning rate 0.01, fixed damping), stepping with CG, and at every update solves the same
// (F + d I) x = g with every method against the exact reference step; or it does the same on a
// recorded run (--replay FILE.h5). Writes per_update.csv, eigen.csv, run.json, fisher.h5 (live
// runs) and, through the analysis library, summary.json, summary.md and the figures.
//
// Exit status: 0 done, 1 the run failed (training fault, I/O, plotting), 2 bad options or input.

#include <fisherkit/agent/config.hpp>
#include <fisherkit/agent/fisher_log_recorder.hpp>
#include <fisherkit/agent/progress.hpp>
#include <fisherkit/agent/trainer.hpp>
#include <fisherkit/analysis/errors.hpp>
#include <fisherkit/analysis/inversion.hpp>
#include <fisherkit/bench/inversion_study.hpp>
#include <fisherkit/bench/replay.hpp>
#include <fisherkit/bench/run_json.hpp>
#include <fisherkit/bench/study_files.hpp>
#include <fisherkit/fisher/fisher_log.hpp>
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
  std::optional<double> damping;
  std::optional<double> solver_rtol;
  std::optional<int> maxit;
  std::optional<std::uint64_t> seed;
  std::string out = "results/inversion";
  std::string replay;
  int every = 1;
  bool figures = true;
  std::optional<int> threads;
};

/// A CLI11 check from a settings table's range, so the option and the setting agree.
CLI::Validator in_range(const solvers::Interval& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && range.contains(v)) return "";
        } catch (const std::exception&) {
        }
        return "must be a number " + range.describe() + ", not '" + text + "'";
      },
      range.describe());
}

/// Bad options or input: reported with exit status 2 before anything is written.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string status_line(const bench::UpdateReport& r) {
  char text[160];
  double cg_angle = std::nan(""), qlp_angle = std::nan("");
  for (const auto& m : r.methods) {
    if (m.method->name == "cg") cg_angle = m.angle_to_exact;
    if (m.method->name == "minres-qlp") qlp_angle = m.angle_to_exact;
  }
  std::snprintf(text, sizeof text, "update %lld  angle cg %.2e qlp %.2e  lmax %.1f",
                static_cast<long long>(r.update), cg_angle, qlp_angle, r.eigen.lambda_max_exact);
  return text;
}

bench::StudyOptions study_options(double rtol, int maxit, std::uint64_t seed) {
  bench::StudyOptions o;
  o.krylov = {rtol, maxit};
  o.seed = seed;
  bench::validate(o);
  return o;
}

// --- live training -------------------------------------------------------------------------

agent::Config live_config(const Cli& cli) {
  const std::string env = cli.env.value_or("CartPole-v0");
  agent::Config c = agent::make_preset("ngdqn-cg", env);
  c.episodes = cli.episodes.value_or(100);
  if (cli.stepper) c.solver = *cli.stepper;
  if (cli.damping) c.damping = *cli.damping;
  if (cli.solver_rtol) c.solver_rtol = *cli.solver_rtol;
  if (cli.maxit) c.solver_maxit = *cli.maxit;
  if (cli.seed) c.seed = *cli.seed;
  agent::validate(c);
  return c;
}

bench::RunSettings settings_of(const agent::Config& c, const Cli& cli, const fisher::Mlp& net) {
  bench::RunSettings s;
  s.mode = "train";
  s.preset = c.preset;
  s.env = c.env;
  s.episodes = c.episodes;
  s.stepper = c.solver;
  s.damping = c.damping;
  s.solver_rtol = c.solver_rtol;
  s.maxit = c.solver_maxit;
  s.seed = c.seed;
  s.every = cli.every;
  s.layers = net.spec().layers;
  s.activation = std::string(fisher::to_string(net.spec().activation));
  s.batch_size = c.batch_size;
  s.memory_size = c.memory_size;
  s.learning_rate = c.learning_rate;
  return s;
}

std::int64_t run_live(const agent::Config& config, const Cli& cli, const fs::path& out,
                      bench::RunSettings& settings) {
  agent::Trainer trainer(config);
  settings = settings_of(config, cli, trainer.network());
  bench::write_json_atomically(out / "run.json",
                               bench::run_json(settings, std::nullopt, std::nullopt));

  bench::InversionStudy study(study_options(config.solver_rtol, config.solver_maxit, config.seed));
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
    if (v.update % cli.every != 0) return;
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

std::int64_t run_replay(const Cli& cli, const fs::path& out, bench::RunSettings& settings) {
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
  settings.solver_rtol =
      cli.solver_rtol.value_or(recorded ? recorded->solver_rtol : preset.solver_rtol);
  settings.maxit = cli.maxit.value_or(recorded ? recorded->maxit : preset.solver_maxit);
  settings.seed = cli.seed.value_or(recorded ? recorded->seed : h.seed);
  settings.every = cli.every;
  settings.preset = recorded ? recorded->preset : std::string("ngdqn-cg");
  settings.batch_size = recorded ? recorded->batch_size : 0;
  settings.memory_size = recorded ? recorded->memory_size : 0;
  settings.learning_rate = recorded ? recorded->learning_rate : 0.0;
  if (reader->count() > 0) {
    const fisher::Snapshot first = reader->read(0);
    const fisher::Snapshot last = reader->read(reader->count() - 1);
    settings.damping = first.damping;
    settings.stepper = first.solve ? first.solve->solver : std::string("unknown");
    settings.episodes = static_cast<int>(last.episode + 1);
    if (settings.batch_size == 0) settings.batch_size = static_cast<int>(first.states.rows());
  }
  const bench::StudyOptions options =
      study_options(settings.solver_rtol, settings.maxit, settings.seed);
  const std::int64_t count = reader->count();
  reader.reset();

  bench::write_json_atomically(out / "run.json",
                               bench::run_json(settings, std::nullopt, std::nullopt));
  bench::InversionStudy study(options);
  bench::StudyFiles files(out);
  agent::ProgressOptions po;
  po.label = "replay";
  po.unit = "snap";
  agent::ProgressReporter progress(std::max<std::int64_t>(count, 1), po);
  std::string last_status = "empty log";
  const std::int64_t compared =
      bench::replay_fisher_log(cli.replay, study, files, cli.every,
                               [&](std::int64_t done, std::int64_t, const bench::UpdateReport& r) {
                                 last_status = status_line(r);
                                 progress.update(done, last_status);
                               });
  progress.finish(last_status);
  return compared;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The paper's inversion study: NGDQN on CartPole-v0 (100 episodes, stepping with CG), and at "
      "every update (F + d I) x = g solved by every registered method against the exact step "
      "(eigendecomposition of F), with the largest eigenvalue of F by power iteration, Lanczos and "
      "the paper's Appendix C method.",
      "bench_inversion"};
  Cli cli;
  auto* episodes = app.add_option("--episodes", cli.episodes, "Training episodes (default 100)")
                       ->check(CLI::PositiveNumber);
  auto* env = app.add_option("--env", cli.env, "Environment (default CartPole-v0)");
  auto* stepper =
      app.add_option("--stepper", cli.stepper,
                     "Solver that steps the agent (default cg): " + solvers::method_list());
  auto* damping = app.add_option("--damping", cli.damping, "Fixed damping d (default: preset's, 6)")
                      ->check(CLI::PositiveNumber);
  app.add_option("--solver-rtol", cli.solver_rtol,
                 "Relative tolerance of the Krylov solvers, live and compared (default 1e-4)")
      ->check(in_range(solvers::KrylovSettings::rtol_range));
  app.add_option("--maxit", cli.maxit, "Iteration cap of the Krylov solvers (default 50)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", cli.seed,
                 "Seed of the run and the estimators' start vectors (default 0)");
  app.add_option("--out", cli.out, "Output folder (default results/inversion)");
  auto* replay = app.add_option("--replay", cli.replay,
                                "Run the comparison on a Fisher log instead of training")
                     ->check(CLI::ExistingFile);
  app.add_option("--every", cli.every, "Compare (and log) every K-th update (default 1)")
      ->check(CLI::PositiveNumber);
  app.add_flag("!--no-figures", cli.figures, "Write the tables but skip gnuplot");
  app.add_option("--threads", cli.threads,
                 "For every method, live and compared (recorded in run.json): " +
                     std::string(solvers::BlasSettings::threads_doc))
      ->check(in_range(solvers::BlasSettings::threads_range));
  for (auto* o : {episodes, env, stepper, damping}) replay->excludes(o);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "bench_inversion: %s\n%s", e.what(), "Run with --help for the options.\n");
    return 2;
  }

  if (cli.threads) solvers::set_blas_threads(*cli.threads);
  const fs::path out(cli.out);
  const auto start = std::chrono::steady_clock::now();
  bench::RunSettings settings;
  std::int64_t updates = 0;
  try {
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
    updates = config ? run_live(*config, cli, out, settings) : run_replay(cli, out, settings);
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
    bench::write_json_atomically(out / "run.json", bench::run_json(settings, updates, wall));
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
