// The training loop as a library: TD targets, determinism, checkpoint round trips and layout, the
// update observer's contract, every solver on the live system, damping adaptation, the NaN stop,
// and step-by-step control.

#include "fisherkit/agent/binary_io.hpp"
#include "fisherkit/agent/natural_gradient_solver.hpp"
#include "fisherkit/agent/td_targets.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

using namespace fisherkit::agent;
using ::testing::HasSubstr;

namespace {

// A short CartPole-v0 run: small batch and memory so updates start at once and stay cheap.
Config small(const char* preset, std::uint64_t seed = 3) {
  Config c = make_preset(preset, "CartPole-v0");
  c.seed = seed;
  c.episodes = 10;
  c.batch_size = 32;
  c.memory_size = 2000;
  c.learning_starts = c.algorithm == Algorithm::dqn ? 40 : 0;
  c.hidden_layers = {16};
  if (c.algorithm == Algorithm::ngdqn) c.learning_rate = 0.1;
  if (c.target_update_every > 1) c.target_update_every = 50;
  return c;
}

void expect_same_deterministic_columns(const std::vector<EpisodeRecord>& a,
                                       const std::vector<EpisodeRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].episode, b[i].episode);
    EXPECT_EQ(a[i].steps, b[i].steps) << "episode " << i;
    EXPECT_EQ(a[i].ret, b[i].ret) << "episode " << i;
    EXPECT_EQ(a[i].epsilon, b[i].epsilon) << "episode " << i;
    EXPECT_EQ(a[i].learning_rate, b[i].learning_rate) << "episode " << i;
    EXPECT_EQ(a[i].damping, b[i].damping) << "episode " << i;
    EXPECT_EQ(a[i].solver_iterations, b[i].solver_iterations) << "episode " << i;
  }
}

}  // namespace

TEST(TdTargets, TerminalTransitionsNeverBootstrap) {
  fisherkit::fisher::Mlp net({{2, 3, 2}, fisherkit::fisher::Activation::tanh});
  std::mt19937_64 rng(1);
  const Eigen::VectorXd theta = net.init_params(rng);
  Batch b;
  b.states = Eigen::MatrixXd::Random(3, 2);
  b.next_states = Eigen::MatrixXd::Random(3, 2);
  b.actions = Eigen::VectorXi::Zero(3);
  b.rewards = (Eigen::VectorXd(3) << 1.0, -2.0, 0.5).finished();
  b.terminal = {0, 1, 0};
  fisherkit::fisher::MlpWorkspace ws;
  Eigen::VectorXd y(3);
  td_targets(net, theta, b, 0.9, ws, y);
  const Eigen::MatrixXd qn = net(theta, b.next_states);
  EXPECT_DOUBLE_EQ(y[0], 1.0 + 0.9 * qn.row(0).maxCoeff());
  EXPECT_DOUBLE_EQ(y[1], -2.0);
  EXPECT_DOUBLE_EQ(y[2], 0.5 + 0.9 * qn.row(2).maxCoeff());
}

// td_targets leaves ws pointing at batch.next_states (Mlp::forward keeps a pointer to its
// states): a temporary batch would dangle, so it does not compile.
template <class B>
concept TdTargetsTakes = requires(const fisherkit::fisher::Mlp& net, const Eigen::VectorXd& theta,
                                  B&& batch, fisherkit::fisher::MlpWorkspace& ws,
                                  Eigen::VectorXd& targets) {
  td_targets(net, theta, std::forward<B>(batch), 0.9, ws, targets);
};
static_assert(TdTargetsTakes<const Batch&>);
static_assert(TdTargetsTakes<Batch&>);
static_assert(!TdTargetsTakes<Batch>);
static_assert(!TdTargetsTakes<Batch&&>);

TEST(TdTargets, TimeLimitEndsAreTerminalUnlessBootstrappingIsAsked) {
  EXPECT_TRUE(is_terminal(true, false, false));
  EXPECT_TRUE(is_terminal(true, false, true));   // terminated never bootstraps
  EXPECT_TRUE(is_terminal(false, true, false));  // the paper's Gym: a time limit is done
  EXPECT_FALSE(is_terminal(false, true, true));
  EXPECT_FALSE(is_terminal(false, false, false));
}

class Determinism : public ::testing::TestWithParam<const char*> {};

TEST_P(Determinism, SameSeedSameRunDifferentSeedDifferentRun) {
  Trainer a(small(GetParam())), b(small(GetParam())), c(small(GetParam(), 4));
  a.run();
  b.run();
  c.run();
  EXPECT_GT(a.updates(), 0);
  expect_same_deterministic_columns(a.history(), b.history());
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
}

TEST_P(Determinism, CheckpointAndResumeContinueIdentically) {
  Trainer whole(small(GetParam()));
  whole.run();
  const fisherkit::test_support::ScratchFolder scratch("agent");
  const std::string path = (scratch / "checkpoint.bin").string();
  {
    Trainer first(small(GetParam()));
    first.run(5);
    first.save_checkpoint(path);
  }
  Trainer resumed(small(GetParam()));
  resumed.load_checkpoint(path);
  EXPECT_EQ(resumed.episodes_done(), 5);
  resumed.run();
  expect_same_deterministic_columns(whole.history(), resumed.history());
  EXPECT_EQ(whole.parameters(), resumed.parameters());
  EXPECT_EQ(whole.total_steps(), resumed.total_steps());
  EXPECT_EQ(whole.epsilon(), resumed.epsilon());
}

INSTANTIATE_TEST_SUITE_P(Presets, Determinism,
                         ::testing::Values("ngdqn-minresqlp", "ngdqn-cg", "dqn", "dqn-target"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (auto& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

TEST(Checkpoint, RejectsAnotherConfigurationAndGarbage) {
  const fisherkit::test_support::ScratchFolder scratch("agent");
  const std::string path = (scratch / "checkpoint.bin").string();
  Trainer t(small("ngdqn-minresqlp"));
  t.run(1);
  t.save_checkpoint(path);
  Config other = small("ngdqn-minresqlp");
  other.learning_rate = 0.2;
  Trainer u(other);
  EXPECT_THROW(u.load_checkpoint(path), std::runtime_error);
  {
    std::ofstream f(path, std::ios::trunc);
    f << "not a checkpoint";
  }
  EXPECT_THROW(t.load_checkpoint(path), std::runtime_error);
  EXPECT_THROW(t.load_checkpoint(path + ".missing"), std::runtime_error);
}

// The first update sees θ₀: the network's init_params on the run's init stream, for either init.
TEST(Initialisation, ThetaZeroIsTheConfiguredInitOnTheInitStream) {
  for (const fisherkit::fisher::Init init :
       {fisherkit::fisher::Init::glorot, fisherkit::fisher::Init::normal}) {
    Config c = small("ngdqn-cg");
    c.init = init;
    Trainer t(c);
    Eigen::VectorXd first;
    t.set_update_observer([&](const UpdateView& v) {
      if (v.update == 0) first = v.theta;
    });
    while (first.size() == 0 && t.episodes_done() < c.episodes) t.run_episode();
    std::mt19937_64 rng(stream_seed(c.seed, 1));
    ASSERT_EQ(first, t.network().init_params(rng, init)) << to_string(init);
    // N(0, 1) weights are some 5 times Glorot's U(±0.53) for the 4-16 layer, in norm.
    const double norm = first.norm();
    if (init == fisherkit::fisher::Init::normal)
      EXPECT_GT(norm, 8.0);
    else
      EXPECT_LT(norm, 4.0);
  }
}

TEST(UpdateObserver, SeesEveryUpdateBeforeTheStepAndTheStepIsThetaMinusAlphaX) {
  Trainer t(small("ngdqn-minresqlp"));
  std::int64_t calls = 0;
  Eigen::VectorXd expected_next;
  t.set_update_observer([&](const UpdateView& v) {
    EXPECT_EQ(v.update, calls);
    if (calls > 0) {
      EXPECT_EQ(v.theta, expected_next) << "update " << v.update;
    }
    EXPECT_EQ(v.states.rows(), 32);
    EXPECT_EQ(v.states.cols(), 4);
    EXPECT_EQ(v.actions.size(), 32);
    EXPECT_EQ(v.targets.size(), 32);
    EXPECT_EQ(v.grad.size(), v.theta.size());
    EXPECT_EQ(v.solve.x.size(), v.theta.size());
    EXPECT_EQ(v.stepper, "minres-qlp");
    EXPECT_DOUBLE_EQ(v.damping, 6.0);
    EXPECT_EQ(v.fisher.size(), v.theta.size());
    expected_next = v.theta - v.learning_rate * v.solve.x;
    ++calls;
  });
  t.run(4);
  EXPECT_GT(calls, 0);
  EXPECT_EQ(calls, t.updates());
  EXPECT_EQ(t.parameters(), expected_next);
}

TEST(UpdateObserver, LearningRateDecaysByTheFactorAfterEveryUpdate) {
  Trainer t(small("ngdqn-cg"));
  std::vector<double> rates;
  t.set_update_observer([&](const UpdateView& v) { rates.push_back(v.learning_rate); });
  t.run(4);
  ASSERT_GT(rates.size(), 2u);
  for (std::size_t i = 1; i < rates.size(); ++i)
    EXPECT_DOUBLE_EQ(rates[i], rates[i - 1] * (1 - 7e-5));
  EXPECT_DOUBLE_EQ(t.learning_rate(), rates.back() * (1 - 7e-5));
}

// Every method solves the live system (F + d I) x = g of a real update to its tolerance.
TEST(NaturalGradientSolver, EveryMethodSolvesTheLiveSystem) {
  Trainer t(small("ngdqn-minresqlp"));
  int checked = 0;
  t.set_update_observer([&](const UpdateView& v) {
    if (v.update % 20 != 0) return;
    for (const char* method : {"minres-qlp", "cg", "minres-qlp-jacobi", "cg-jacobi", "cholesky",
                               "gauss-jordan", "lapack-inverse", "cholmod", "woodbury"}) {
      NaturalGradientSolver s({method, 1e-10, 500});
      fisherkit::solvers::SolveResult r;
      s.solve(v.fisher, v.grad, v.damping, r);
      Eigen::VectorXd fx(v.grad.size());
      v.fisher.apply(r.x, fx);
      const double rel = (fx + v.damping * r.x - v.grad).norm() / v.grad.norm();
      EXPECT_LT(rel, 1e-8) << method << " at update " << v.update;
    }
    ++checked;
  });
  t.run(5);
  EXPECT_GT(checked, 0);
}

// One solver per method kept for a whole run, as the trainer keeps its own: what each method
// reuses across updates (workspaces, CHOLMOD's symbolic analysis) never carries one update's system
// into the next.
TEST(NaturalGradientSolver, ASolverKeptAcrossUpdatesSolvesEachUpdatesSystem) {
  const std::vector<std::string> methods = {"minres-qlp",     "cg",       "minres-qlp-jacobi",
                                            "cg-jacobi",      "cholesky", "gauss-jordan",
                                            "lapack-inverse", "cholmod",  "woodbury"};
  std::vector<NaturalGradientSolver> kept;
  for (const auto& m : methods) kept.emplace_back(NaturalGradientSolverOptions{m, 1e-10, 500});
  Trainer t(small("ngdqn-minresqlp"));
  int checked = 0;
  t.set_update_observer([&](const UpdateView& v) {
    if (v.update % 7 != 0) return;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      fisherkit::solvers::SolveResult r;
      kept[i].solve(v.fisher, v.grad, v.damping, r);
      NaturalGradientSolver fresh({methods[i], 1e-10, 500});
      fisherkit::solvers::SolveResult f;
      fresh.solve(v.fisher, v.grad, v.damping, f);
      EXPECT_LE((r.x - f.x).norm(), 1e-12 * f.x.norm()) << methods[i] << " at " << v.update;
      Eigen::VectorXd fx(v.grad.size());
      v.fisher.apply(r.x, fx);
      EXPECT_LT((fx + v.damping * r.x - v.grad).norm() / v.grad.norm(), 1e-8)
          << methods[i] << " at update " << v.update;
    }
    ++checked;
  });
  t.run(5);
  EXPECT_GT(checked, 2);
}

// K-FAC as the live solver: its model of F comes from the trainer's own forward pass, and every
// step it takes is finite and a descent direction for the TD loss.
TEST(NaturalGradientSolver, KfacStepsALiveRunAlongDescentDirections) {
  Config c = small("ngdqn-minresqlp");
  c.solver = "kfac";
  Trainer t(c);
  int checked = 0;
  t.set_update_observer([&](const UpdateView& v) {
    EXPECT_EQ(v.stepper, "kfac");
    EXPECT_EQ(v.solve.status, fisherkit::solvers::Status::approximate) << v.solve.message;
    ASSERT_TRUE(v.solve.x.allFinite());
    EXPECT_GT(v.grad.dot(v.solve.x), 0) << "update " << v.update;
    EXPECT_EQ(v.solve.stats.iterations, 0);
    ++checked;
  });
  t.run(5);
  EXPECT_GT(checked, 10);
}

TEST(NaturalGradientSolver, RejectsUnknownMethodsAndBadOptions) {
  EXPECT_THROW(NaturalGradientSolver({"qr", 1e-4, 30}), std::invalid_argument);
  EXPECT_THROW(NaturalGradientSolver({"cg", 0.0, 30}), std::invalid_argument);
  EXPECT_THROW(NaturalGradientSolver({"cg", 1e-4, 0}), std::invalid_argument);
}

TEST(Damping, FixedStaysAndLevenbergMarquardtMoves) {
  Trainer fixed(small("ngdqn-minresqlp"));
  fixed.run(5);
  EXPECT_GT(fixed.updates(), 0);
  EXPECT_DOUBLE_EQ(fixed.damping(), 6.0);
  Config c = small("ngdqn-minresqlp");
  c.adapt_damping = true;
  Trainer adapted(c);
  adapted.run(5);
  EXPECT_NE(adapted.damping(), 6.0);
  for (const auto& r : adapted.history()) EXPECT_GT(r.damping, 0.0);
}

TEST(Damping, TheAdaptedDampingStaysAtOrBelowItsCeiling) {
  Config c = small("ngdqn-minresqlp");
  c.adapt_damping = true;
  c.learning_rate = 2;  // steps long enough to overshoot: ρ < 1/4
  auto dampings = [](const Config& config) {
    Trainer t(config);
    std::vector<double> seen;
    t.set_update_observer([&](const UpdateView& v) { seen.push_back(v.damping); });
    t.run(10);
    seen.push_back(t.damping());
    return seen;
  };
  const auto free = dampings(c);
  ASSERT_GT(*std::max_element(free.begin(), free.end()), 6.0);  // the rule raises d here
  c.damping_max = 6.0;
  const auto capped = dampings(c);
  ASSERT_GT(capped.size(), 1u);
  for (double d : capped) EXPECT_LE(d, 6.0);
}

TEST(Damping, ARunWhoseStepsStopChangingTheLossKeepsAFiniteDamping) {
  // α so small that θ − α x == θ: ρ = 0 on every update, and d grows by 3/2 each time. Without
  // the ceiling this run stopped in its 19th episode on "damping must be finite and > 0, got inf".
  Config c = make_preset("ngdqn-cg", "LunarLander-v2");
  c.seed = 0;
  c.solver = "woodbury";
  c.adapt_damping = true;
  c.learning_rate = 1e-19;
  c.learning_rate_decay = 0;
  c.hidden_layers = {16};
  c.batch_size = 32;
  Trainer t(c);
  ASSERT_NO_THROW(t.run(25));
  EXPECT_DOUBLE_EQ(t.damping(), c.damping_max);
}

TEST(Faults, ANonFiniteStepStopsTheRunNamingUpdateAndEpisode) {
  Config c = small("ngdqn-minresqlp");
  c.learning_rate = 1e308;  // θ − α x overflows within a few updates
  Trainer t(c);
  try {
    t.run();
    FAIL() << "the run should have stopped";
  } catch (const TrainingFault& f) {
    EXPECT_THAT(f.what(), HasSubstr("non-finite"));
    EXPECT_THAT(f.what(), HasSubstr("update " + std::to_string(f.update())));
    EXPECT_THAT(f.what(), HasSubstr("episode " + std::to_string(f.episode())));
  }
}

TEST(Trainer, RejectsUnknownEnvironmentsAndContinuousActions) {
  Config c = small("ngdqn-minresqlp");
  c.env = "Pong-v0";
  EXPECT_THROW(Trainer{c}, std::invalid_argument);
}

TEST(Trainer, EpisodeRecordsAreConsistent) {
  Trainer t(small("dqn-target"));
  t.run();
  EXPECT_GT(t.updates(), 0);
  std::int64_t steps = 0;
  for (std::size_t i = 0; i < t.history().size(); ++i) {
    const auto& r = t.history()[i];
    EXPECT_EQ(r.episode, static_cast<std::int64_t>(i));
    EXPECT_EQ(r.ret, r.steps);  // CartPole: +1 per step
    EXPECT_EQ(r.solver_iterations, 0.0);
    steps += r.steps;
  }
  EXPECT_EQ(steps, t.total_steps());
  EXPECT_FALSE(t.best_100().has_value());
}

// Observing a run does not change it, bit for bit (the observer is handed the FisherOperator the
// stepper solves with, on the TD loss's forward pass).
TEST(Trainer, ObservingARunDoesNotChangeIt) {
  for (const char* preset : {"ngdqn-minresqlp", "ngdqn-cg"}) {
    Trainer plain(small(preset)), observed(small(preset));
    std::int64_t seen = 0;
    observed.set_update_observer([&](const UpdateView&) { ++seen; });
    plain.run(5);
    observed.run(5);
    EXPECT_GT(seen, 0);
    EXPECT_EQ(plain.parameters(), observed.parameters()) << preset;
    expect_same_deterministic_columns(plain.history(), observed.history());
  }
}

// run_episode() is begin_episode(), step() until it returns true, and end_episode().
TEST(Trainer, StepByStepIsRunEpisode) {
  for (const char* preset : {"ngdqn-cg", "dqn-target"}) {
    Trainer whole(small(preset)), stepped(small(preset));
    whole.run(6);
    std::int64_t steps = 0;
    for (int e = 0; e < 6; ++e) {
      stepped.begin_episode();
      EXPECT_TRUE(stepped.in_episode());
      while (!stepped.step()) ++steps;
      ++steps;
      EXPECT_TRUE(stepped.in_episode());
      const EpisodeRecord r = stepped.end_episode();
      EXPECT_FALSE(stepped.in_episode());
      EXPECT_EQ(r.episode, e);
    }
    EXPECT_EQ(steps, whole.total_steps());
    EXPECT_EQ(stepped.total_steps(), whole.total_steps());
    EXPECT_EQ(stepped.parameters(), whole.parameters()) << preset;
    expect_same_deterministic_columns(whole.history(), stepped.history());
  }
}

TEST(Trainer, StepCallsOutOfOrderAndMidEpisodeCheckpointsAreRefused) {
  const fisherkit::test_support::ScratchFolder scratch("agent");
  const std::string path = (scratch / "checkpoint.bin").string();
  Trainer t(small("ngdqn-minresqlp"));
  EXPECT_THROW(t.step(), std::logic_error);
  EXPECT_THROW(t.end_episode(), std::logic_error);
  t.begin_episode();
  EXPECT_THROW(t.begin_episode(), std::logic_error);
  EXPECT_THROW(t.end_episode(), std::logic_error);  // the episode has not ended
  EXPECT_THROW(t.save_checkpoint(path), std::logic_error);
  EXPECT_FALSE(std::filesystem::exists(path));
  t.step();
  // run_episode() finishes the running episode.
  const EpisodeRecord r = t.run_episode();
  EXPECT_EQ(r.episode, 0);
  EXPECT_EQ(r.steps, t.total_steps());
  t.save_checkpoint(path);
  t.begin_episode();
  while (!t.step()) {
  }
  EXPECT_THROW(t.step(), std::logic_error);  // after the episode's last step
  // A checkpoint load drops the running episode.
  t.load_checkpoint(path);
  EXPECT_FALSE(t.in_episode());
  EXPECT_EQ(t.episodes_done(), 1);
  EXPECT_EQ(t.run_episode().episode, 1);
}

// The checkpoint's layout, read field by field in the order agent/README.md documents.
TEST(Checkpoint, LayoutIsVersionOneFieldByField) {
  namespace bin = fisherkit::agent::binary;
  const fisherkit::test_support::ScratchFolder scratch("agent");
  for (const char* preset : {"ngdqn-minresqlp", "dqn-target"}) {
    const std::string path = (scratch / (std::string(preset) + ".bin")).string();
    Trainer t(small(preset));
    t.run(5);
    ASSERT_GT(t.updates(), 0);
    t.save_checkpoint(path);
    std::ifstream in(path, std::ios::binary);
    char magic[8];
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic, 8), "FKAGENT1");
    EXPECT_EQ(bin::read<std::uint32_t>(in, "version"), 1u);
    EXPECT_EQ(nlohmann::json::parse(bin::read_string(in, "config")), to_json(t.config()));
    EXPECT_EQ(bin::read<std::int64_t>(in, "episodes"), t.episodes_done());
    EXPECT_EQ(bin::read<std::int64_t>(in, "steps"), t.total_steps());
    EXPECT_EQ(bin::read<std::int64_t>(in, "updates"), t.updates());
    EXPECT_EQ(bin::read<double>(in, "lr"), t.learning_rate());
    EXPECT_EQ(bin::read<double>(in, "damping"), t.damping());
    const double wall = bin::read<double>(in, "wall");
    EXPECT_GE(wall, t.history().back().wall_seconds);
    EXPECT_LE(wall, t.wall_seconds());
    const auto timing = t.timing();
    const double n = static_cast<double>(t.updates());
    EXPECT_DOUBLE_EQ(bin::read<double>(in, "update seconds") / n, timing.mean_update_seconds);
    EXPECT_DOUBLE_EQ(bin::read<double>(in, "solve seconds") / n, timing.mean_solve_seconds);
    EXPECT_DOUBLE_EQ(bin::read<double>(in, "iterations") / n, timing.mean_solver_iterations);
    EXPECT_EQ(bin::read_eigen(in, "theta"), t.parameters());
    EXPECT_EQ(bin::read_eigen(in, "target").size(), t.parameters().size());
    const auto has_adam = bin::read<std::uint8_t>(in, "adam flag");
    EXPECT_EQ(has_adam, t.config().algorithm == Algorithm::dqn ? 1 : 0);
    if (has_adam) {
      EXPECT_EQ(bin::read<std::int64_t>(in, "adam steps"), t.updates());
      EXPECT_EQ(bin::read_eigen(in, "m").size(), t.parameters().size());
      EXPECT_EQ(bin::read_eigen(in, "v").size(), t.parameters().size());
    }
    bin::read<std::int32_t>(in, "eps kind");
    for (const char* what : {"start", "decay", "final"}) bin::read<double>(in, what);
    bin::read<std::int64_t>(in, "eps steps");
    EXPECT_EQ(bin::read<std::int64_t>(in, "eps t"), t.total_steps());
    EXPECT_EQ(bin::read<double>(in, "eps value"), t.epsilon());
    EXPECT_EQ(bin::read<std::int32_t>(in, "capacity"), t.config().memory_size);
    EXPECT_EQ(bin::read<std::int32_t>(in, "obs"), 4);
    const auto size = bin::read<std::int32_t>(in, "size");
    EXPECT_EQ(size, std::min<std::int64_t>(t.total_steps(), t.config().memory_size));
    bin::read<std::int32_t>(in, "next");
    EXPECT_EQ(bin::read_vector<double>(in, "states").size(), 4u * size);
    EXPECT_EQ(bin::read_vector<double>(in, "next states").size(), 4u * size);
    EXPECT_EQ(bin::read_vector<int>(in, "actions").size(), std::size_t(size));
    EXPECT_EQ(bin::read_vector<double>(in, "rewards").size(), std::size_t(size));
    EXPECT_EQ(bin::read_vector<std::uint8_t>(in, "terminal").size(), std::size_t(size));
    bin::read_string(in, "explore engine");
    bin::read_string(in, "replay engine");
    ASSERT_EQ(bin::read<std::uint64_t>(in, "records"), t.history().size());
    for (const auto& r : t.history()) {
      EXPECT_EQ(bin::read<std::int64_t>(in, "episode"), r.episode);
      EXPECT_EQ(bin::read<int>(in, "steps"), r.steps);
      EXPECT_EQ(bin::read<double>(in, "return"), r.ret);
      EXPECT_EQ(bin::read<double>(in, "epsilon"), r.epsilon);
      EXPECT_EQ(bin::read<double>(in, "learning rate"), r.learning_rate);
      EXPECT_EQ(bin::read<double>(in, "damping"), r.damping);
      EXPECT_EQ(bin::read<double>(in, "iterations"), r.solver_iterations);
      EXPECT_EQ(bin::read<double>(in, "solve seconds"), r.solve_seconds);
      EXPECT_EQ(bin::read<double>(in, "wall seconds"), r.wall_seconds);
      EXPECT_EQ(bin::read<std::int64_t>(in, "updates"), r.updates);
    }
    EXPECT_EQ(bin::read<std::uint64_t>(in, "end"), 0x444e454b43484b46ULL);
    EXPECT_EQ(in.peek(), std::char_traits<char>::eof());
  }
}

// The observer's FisherOperator is the one the stepper solved with: on the TD loss's forward
// pass at (θ, batch), the same products as an operator that runs its own, bit for bit.
TEST(UpdateObserver, TheViewsFisherIsTheOperatorTheStepperSolvedWith) {
  for (const char* preset : {"ngdqn-minresqlp", "ngdqn-cg"}) {
    const Config c = small(preset);
    Trainer t(c);
    int checked = 0;
    t.set_update_observer([&](const UpdateView& v) {
      if (v.update % 5 != 0) return;
      EXPECT_EQ(&v.fisher.states(), &v.states);
      EXPECT_EQ(&v.fisher.theta(), &v.theta);
      const fisherkit::fisher::FisherOperator own(v.net, v.theta, v.states, v.fisher_beta);
      Eigen::VectorXd a(own.size()), b(own.size());
      own.apply(v.grad, a);
      v.fisher.apply(v.grad, b);
      EXPECT_EQ(a, b);
      NaturalGradientSolver s({c.solver, c.solver_rtol, c.solver_maxit});
      fisherkit::solvers::SolveResult r;
      s.solve(own, v.grad, v.damping, r);
      EXPECT_EQ(r.x, v.solve.x) << preset << " update " << v.update;
      EXPECT_EQ(r.stats.iterations, v.solve.stats.iterations);
      ++checked;
    });
    t.run(4);
    EXPECT_GT(checked, 0);
  }
}
