#include "fisherkit/agent/trainer.hpp"

#include "fisherkit/agent/adam.hpp"
#include "fisherkit/agent/binary_io.hpp"
#include "fisherkit/agent/damping.hpp"
#include "fisherkit/agent/exploration.hpp"
#include "fisherkit/agent/huber.hpp"
#include "fisherkit/agent/natural_gradient_solver.hpp"
#include "fisherkit/agent/replay_memory.hpp"
#include "fisherkit/agent/td_targets.hpp"
#include "fisherkit/envs/env.hpp"
#include "fisherkit/fisher/td_loss.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fisherkit::agent {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr char kMagic[8] = {'F', 'K', 'A', 'G', 'E', 'N', 'T', '1'};
constexpr std::uint32_t kCheckpointVersion = 1;
constexpr std::uint64_t kEndMarker = 0x444e454b43484b46ULL;  // "FKHCKEND" backwards

std::string engine_text(const std::mt19937_64& e) {
  std::ostringstream os;
  os << e;
  return os.str();
}

void engine_from(std::mt19937_64& e, const std::string& text, const char* what) {
  std::istringstream is(text);
  is >> e;
  if (!is)
    throw std::runtime_error(std::string("checkpoint has a malformed engine state: ") + what);
}

// The configuration a checkpoint must match: everything but the episode budget (a resumed run
// may be extended).
std::string identity(const Config& c) {
  auto j = to_json(c);
  j.erase("episodes");
  return j.dump();
}

}  // namespace

TrainingFault::TrainingFault(const std::string& what, std::int64_t update, std::int64_t episode)
    : std::runtime_error(what + " (update " + std::to_string(update) + ", episode " +
                         std::to_string(episode) + ")"),
      update_(update),
      episode_(episode) {}

struct Trainer::Impl {
  Config cfg;
  std::unique_ptr<envs::Env> env;
  fisher::Mlp net;
  int inputs, actions;
  Eigen::VectorXd theta, theta_target;
  bool separate_target;
  ReplayMemory memory;
  EpsilonSchedule eps;
  std::mt19937_64 explore_rng, replay_rng;
  std::optional<Adam> adam;
  std::optional<NaturalGradientSolver> ng;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> segments;

  double lr, damping;
  std::int64_t episodes_done = 0, total_steps = 0, updates = 0;
  std::vector<EpisodeRecord> history;
  BestWindowAverage best{100};
  double update_seconds_sum = 0, solve_seconds_sum = 0, iterations_sum = 0;
  double wall_offset = 0;
  Clock::time_point session_start = Clock::now();

  UpdateObserver update_observer;
  EpisodeObserver episode_observer;

  // Reused buffers: nothing below reallocates once the first update has run.
  Batch batch;
  Eigen::VectorXd targets, grad;
  Eigen::MatrixXd state_row, upstream;
  fisher::TdLossWorkspace td_ws;
  fisher::MlpWorkspace next_ws, act_ws, q_ws;
  solvers::SolveResult solve_result;
  std::unique_ptr<fisher::FisherOperator> fisher_op;

  // Per-episode accumulators.
  double ep_iterations = 0, ep_solve_seconds = 0;
  std::int64_t ep_updates = 0;

  static fisher::MlpSpec spec_for(const Config& c, const envs::Env& e) {
    fisher::MlpSpec s;
    s.layers.push_back(e.observation_size());
    for (int h : c.hidden_layers) s.layers.push_back(h);
    s.layers.push_back(e.num_actions());
    s.activation = fisher::activation_from_string(c.activation);
    return s;
  }

  static std::unique_ptr<envs::Env> make_env(const Config& c) {
    auto e = envs::make(c.env);
    if (e->num_actions() < 1)
      throw std::invalid_argument("environment '" + c.env +
                                  "' has continuous actions; NGDQN and DQN need discrete ones");
    return e;
  }

  static EpsilonSchedule schedule_for(const Config& c, const envs::Env& e) {
    if (c.exploration == ExplorationKind::multiplicative)
      return EpsilonSchedule::multiplicative(c.epsilon_start, c.epsilon_decay, c.epsilon_final,
                                             c.epsilon_decay_every == DecayEvery::episode);
    // Baselines' templates: max_timesteps = max_episode_steps × episodes.
    const double max_steps = static_cast<double>(e.max_episode_steps()) * c.episodes;
    const auto steps =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(c.exploration_fraction * max_steps));
    return EpsilonSchedule::linear(c.epsilon_start, c.epsilon_final, steps);
  }

  explicit Impl(Config c)
      : cfg((validate(c), std::move(c))),
        env(make_env(cfg)),
        net(spec_for(cfg, *env)),
        inputs(env->observation_size()),
        actions(env->num_actions()),
        separate_target(cfg.algorithm == Algorithm::dqn && cfg.target_update_every > 1),
        memory(cfg.memory_size, inputs),
        eps(schedule_for(cfg, *env)),
        explore_rng(stream_seed(cfg.seed, 2)),
        replay_rng(stream_seed(cfg.seed, 3)),
        segments(mlp_tensor_segments(net.spec().layers)),
        lr(cfg.learning_rate),
        damping(cfg.damping) {
    std::mt19937_64 init_rng(stream_seed(cfg.seed, 1));
    theta = net.init_params(init_rng);
    theta_target = theta;
    if (cfg.algorithm == Algorithm::dqn)
      adam.emplace(net.num_params(), AdamOptions{cfg.adam_beta1, cfg.adam_beta2, cfg.adam_epsilon});
    else
      ng.emplace(NaturalGradientSolverOptions{cfg.solver, cfg.solver_rtol, cfg.solver_maxit});
    state_row.resize(1, inputs);
    targets.resize(cfg.batch_size);
    grad.resize(net.num_params());
    upstream.resize(cfg.batch_size, actions);
  }

  double wall() const { return wall_offset + seconds_since(session_start); }

  int act(const Eigen::VectorXd& s) {
    std::uniform_real_distribution<double> coin(0.0, 1.0);
    if (coin(explore_rng) < eps.value())
      return std::uniform_int_distribution<int>(0, actions - 1)(explore_rng);
    state_row.row(0) = s.transpose();
    net.forward(theta, state_row, act_ws);
    Eigen::Index best_action = 0;
    act_ws.output().row(0).maxCoeff(&best_action);
    return static_cast<int>(best_action);
  }

  void compute_targets(const Eigen::VectorXd& bootstrap_theta) {
    td_targets(net, bootstrap_theta, batch, cfg.gamma, next_ws, targets);
  }

  [[noreturn]] void fault(const std::string& what) const {
    throw TrainingFault(what, updates, episodes_done);
  }

  void natural_gradient_update() {
    const auto t0 = Clock::now();
    memory.sample(cfg.batch_size, cfg.sample_with_replacement, replay_rng, batch);
    compute_targets(theta);
    if (!targets.allFinite()) fault("non-finite TD target");
    const double loss =
        fisher::td_loss_and_gradient(net, theta, batch.states, batch.actions, targets, grad, td_ws);
    if (!std::isfinite(loss)) fault("non-finite TD loss");
    if (!grad.allFinite()) fault("non-finite TD-loss gradient");
    if (!fisher_op)
      fisher_op =
          std::make_unique<fisher::FisherOperator>(net, theta, batch.states, cfg.fisher_beta);
    else
      fisher_op->refresh();

    const auto ts = Clock::now();
    ng->solve(*fisher_op, grad, damping, solve_result);
    const double solve_seconds = seconds_since(ts);
    const Eigen::VectorXd& x = solve_result.x;
    if (x.size() != theta.size() || !x.allFinite())
      fault("the " + ng->method() + " solver returned a non-finite step (status " +
            std::string(solvers::to_string(solve_result.status)) + ": " + solve_result.message +
            ")");

    if (update_observer) {
      const UpdateView view{updates,      episodes_done, net,       theta,
                            batch.states, batch.actions, targets,   grad,
                            loss,         damping,       lr,        cfg.fisher_beta,
                            solve_result, ng->method(),  *fisher_op};
      update_observer(view);
    }

    const double g_dot_x = cfg.adapt_damping ? grad.dot(x) : 0.0;
    theta.noalias() -= lr * x;
    if (!theta.allFinite()) fault("non-finite parameters after the step");
    if (cfg.adapt_damping) {
      const double loss_new =
          fisher::td_loss(net, theta, batch.states, batch.actions, targets, td_ws);
      if (!std::isfinite(loss_new)) fault("non-finite TD loss after the step");
      damping = lm_update_damping(damping, lm_rho(loss, loss_new, lr, g_dot_x));
    }
    lr *= 1.0 - cfg.learning_rate_decay;

    record_update(seconds_since(t0), solve_seconds, solve_result.stats.iterations);
  }

  void dqn_update() {
    const auto t0 = Clock::now();
    memory.sample(cfg.batch_size, cfg.sample_with_replacement, replay_rng, batch);
    compute_targets(separate_target ? theta_target : theta);
    if (!targets.allFinite()) fault("non-finite TD target");
    net.forward(theta, batch.states, q_ws);
    const auto& q = q_ws.output();
    const int n = batch.size();
    upstream.setZero();
    double loss = 0;
    for (int j = 0; j < n; ++j) {
      const int a = batch.actions[j];
      const double e = q(j, a) - targets[j];
      if (cfg.loss == LossKind::huber) {
        loss += huber(e, cfg.huber_delta);
        upstream(j, a) = huber_derivative(e, cfg.huber_delta) / n;
      } else {
        loss += e * e;
        upstream(j, a) = 2.0 * e / n;
      }
    }
    loss /= n;
    if (!std::isfinite(loss)) fault("non-finite TD loss");
    net.vjp(theta, upstream, q_ws, grad);
    if (!grad.allFinite()) fault("non-finite TD-loss gradient");
    if (cfg.grad_clip == ClipKind::per_tensor)
      clip_per_tensor(grad, segments, cfg.grad_clip_norm);
    else if (cfg.grad_clip == ClipKind::global)
      clip_global_norm(grad, cfg.grad_clip_norm);
    const auto ts = Clock::now();
    adam->step(theta, grad, lr);
    const double step_seconds = seconds_since(ts);
    if (!theta.allFinite()) fault("non-finite parameters after the Adam step");
    lr *= 1.0 - cfg.learning_rate_decay;
    record_update(seconds_since(t0), step_seconds, 0);
  }

  void record_update(double update_seconds, double solve_seconds, int iterations) {
    ++updates;
    ++ep_updates;
    update_seconds_sum += update_seconds;
    solve_seconds_sum += solve_seconds;
    iterations_sum += iterations;
    ep_solve_seconds += solve_seconds;
    ep_iterations += iterations;
  }

  EpisodeRecord run_episode() {
    ep_iterations = ep_solve_seconds = 0;
    ep_updates = 0;
    const auto obs0 = env->reset(episode_seed(cfg.seed, episodes_done));
    Eigen::VectorXd s = Eigen::Map<const Eigen::VectorXf>(obs0.data(), inputs).cast<double>();
    Eigen::VectorXd s2(inputs);
    double ret = 0;
    int steps = 0;
    const int start = std::max(cfg.learning_starts, cfg.batch_size);
    for (;;) {
      const int a = act(s);
      const auto r = env->step(a);
      s2 = Eigen::Map<const Eigen::VectorXf>(r.obs.data(), inputs).cast<double>();
      const bool terminal = is_terminal(r.terminated, r.truncated, cfg.bootstrap_on_truncated);
      memory.push(s, a, r.reward, s2, terminal);
      eps.on_step();
      ++total_steps;
      ret += r.reward;
      ++steps;
      if (memory.size() >= start) {
        if (cfg.algorithm == Algorithm::ngdqn)
          natural_gradient_update();
        else
          dqn_update();
        if (separate_target && total_steps % cfg.target_update_every == 0) theta_target = theta;
      }
      if (r.terminated || r.truncated) break;
      s.swap(s2);
    }
    eps.on_episode_end();

    EpisodeRecord rec;
    rec.episode = episodes_done;
    rec.steps = steps;
    rec.ret = ret;
    rec.epsilon = eps.value();
    rec.learning_rate = lr;
    rec.damping = cfg.algorithm == Algorithm::ngdqn ? damping : 0.0;
    rec.updates = ep_updates;
    rec.solver_iterations = ep_updates ? ep_iterations / static_cast<double>(ep_updates) : 0.0;
    rec.solve_seconds = ep_updates ? ep_solve_seconds / static_cast<double>(ep_updates) : 0.0;
    rec.wall_seconds = wall();
    history.push_back(rec);
    best.push(ret);
    ++episodes_done;
    if (episode_observer) episode_observer(rec);
    return rec;
  }

  void save(const std::string& path) const {
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write checkpoint " + tmp);
      out.write(kMagic, sizeof kMagic);
      binary::write(out, kCheckpointVersion);
      binary::write_string(out, to_json(cfg).dump());
      binary::write(out, episodes_done);
      binary::write(out, total_steps);
      binary::write(out, updates);
      binary::write(out, lr);
      binary::write(out, damping);
      binary::write(out, wall());
      binary::write(out, update_seconds_sum);
      binary::write(out, solve_seconds_sum);
      binary::write(out, iterations_sum);
      binary::write_vector(out, theta);
      binary::write_vector(out, theta_target);
      binary::write<std::uint8_t>(out, adam ? 1 : 0);
      if (adam) adam->save(out);
      eps.save(out);
      memory.save(out);
      binary::write_string(out, engine_text(explore_rng));
      binary::write_string(out, engine_text(replay_rng));
      binary::write<std::uint64_t>(out, history.size());
      for (const auto& r : history) {
        binary::write(out, r.episode);
        binary::write(out, r.steps);
        binary::write(out, r.ret);
        binary::write(out, r.epsilon);
        binary::write(out, r.learning_rate);
        binary::write(out, r.damping);
        binary::write(out, r.solver_iterations);
        binary::write(out, r.solve_seconds);
        binary::write(out, r.wall_seconds);
        binary::write(out, r.updates);
      }
      binary::write(out, kEndMarker);
      out.flush();
      if (!out) throw std::runtime_error("error writing checkpoint " + tmp);
    }
    // fsync the data before the rename so a crash leaves either the old or the new checkpoint.
    if (std::FILE* f = std::fopen(tmp.c_str(), "rb")) {
      fflush(f);
      std::fclose(f);
    }
    std::filesystem::rename(tmp, path);
  }

  void load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open checkpoint " + path);
    char magic[8];
    if (!in.read(magic, sizeof magic) || std::string(magic, 8) != std::string(kMagic, 8))
      throw std::runtime_error(path + " is not a fisherkit agent checkpoint");
    const auto version = binary::read<std::uint32_t>(in, "version");
    if (version != kCheckpointVersion)
      throw std::runtime_error(path + ": checkpoint version " + std::to_string(version) +
                               ", this build reads version " + std::to_string(kCheckpointVersion));
    const Config saved = config_from_json(nlohmann::json::parse(binary::read_string(in, "config")));
    if (identity(saved) != identity(cfg))
      throw std::runtime_error(path + " was written by a run with a different configuration");
    const auto n_episodes = binary::read<std::int64_t>(in, "episode count");
    const auto n_steps = binary::read<std::int64_t>(in, "step count");
    const auto n_updates = binary::read<std::int64_t>(in, "update count");
    const auto lr_saved = binary::read<double>(in, "learning rate");
    const auto damping_saved = binary::read<double>(in, "damping");
    const auto wall_saved = binary::read<double>(in, "wall time");
    const auto us = binary::read<double>(in, "update time");
    const auto ss = binary::read<double>(in, "solve time");
    const auto is = binary::read<double>(in, "iterations");
    auto th = binary::read_eigen(in, "parameters");
    auto tt = binary::read_eigen(in, "target parameters");
    if (th.size() != theta.size() || tt.size() != theta.size())
      throw std::runtime_error(path + ": parameter vector of the wrong size");
    const auto has_adam = binary::read<std::uint8_t>(in, "optimiser flag");
    if ((has_adam != 0) != adam.has_value())
      throw std::runtime_error(path + ": optimiser state does not match the algorithm");
    Adam adam_saved = adam ? *adam : Adam(1);
    if (adam) adam_saved.load(in);
    EpsilonSchedule eps_saved = eps;
    eps_saved.load(in);
    ReplayMemory memory_saved(memory.capacity(), memory.observation_size());
    memory_saved.load(in);
    std::mt19937_64 explore_saved, replay_saved;
    engine_from(explore_saved, binary::read_string(in, "exploration engine"), "exploration");
    engine_from(replay_saved, binary::read_string(in, "replay engine"), "replay");
    const auto n_records = binary::read<std::uint64_t>(in, "episode records");
    if (n_records != static_cast<std::uint64_t>(n_episodes))
      throw std::runtime_error(path + ": episode records do not match the episode count");
    std::vector<EpisodeRecord> records(n_records);
    for (auto& r : records) {
      r.episode = binary::read<std::int64_t>(in, "episode record");
      r.steps = binary::read<int>(in, "episode record");
      r.ret = binary::read<double>(in, "episode record");
      r.epsilon = binary::read<double>(in, "episode record");
      r.learning_rate = binary::read<double>(in, "episode record");
      r.damping = binary::read<double>(in, "episode record");
      r.solver_iterations = binary::read<double>(in, "episode record");
      r.solve_seconds = binary::read<double>(in, "episode record");
      r.wall_seconds = binary::read<double>(in, "episode record");
      r.updates = binary::read<std::int64_t>(in, "episode record");
    }
    if (binary::read<std::uint64_t>(in, "end marker") != kEndMarker)
      throw std::runtime_error(path + ": checkpoint is corrupt (bad end marker)");

    // Everything read: commit.
    episodes_done = n_episodes;
    total_steps = n_steps;
    updates = n_updates;
    lr = lr_saved;
    damping = damping_saved;
    wall_offset = wall_saved;
    session_start = Clock::now();
    update_seconds_sum = us;
    solve_seconds_sum = ss;
    iterations_sum = is;
    theta = th;
    theta_target = tt;
    if (adam) *adam = adam_saved;
    eps = eps_saved;
    memory = std::move(memory_saved);
    explore_rng = explore_saved;
    replay_rng = replay_saved;
    history = std::move(records);
    best = BestWindowAverage(100);
    for (const auto& r : history) best.push(r.ret);
    fisher_op.reset();
  }
};

Trainer::Trainer(Config config) : impl_(std::make_unique<Impl>(std::move(config))) {}
Trainer::~Trainer() = default;

const Config& Trainer::config() const {
  return impl_->cfg;
}
void Trainer::set_update_observer(UpdateObserver o) {
  impl_->update_observer = std::move(o);
}
void Trainer::set_episode_observer(EpisodeObserver o) {
  impl_->episode_observer = std::move(o);
}
EpisodeRecord Trainer::run_episode() {
  return impl_->run_episode();
}
void Trainer::run(std::int64_t episodes) {
  while (impl_->episodes_done < episodes) impl_->run_episode();
}
std::int64_t Trainer::episodes_done() const {
  return impl_->episodes_done;
}
std::int64_t Trainer::total_steps() const {
  return impl_->total_steps;
}
std::int64_t Trainer::updates() const {
  return impl_->updates;
}
const std::vector<EpisodeRecord>& Trainer::history() const {
  return impl_->history;
}
std::optional<double> Trainer::best_100() const {
  return impl_->best.best();
}
UpdateTiming Trainer::timing() const {
  UpdateTiming t;
  t.updates = impl_->updates;
  if (t.updates > 0) {
    const double n = static_cast<double>(t.updates);
    t.mean_update_seconds = impl_->update_seconds_sum / n;
    t.mean_solve_seconds = impl_->solve_seconds_sum / n;
    t.mean_solver_iterations = impl_->iterations_sum / n;
  }
  return t;
}
const fisher::Mlp& Trainer::network() const {
  return impl_->net;
}
const Eigen::VectorXd& Trainer::parameters() const {
  return impl_->theta;
}
double Trainer::epsilon() const {
  return impl_->eps.value();
}
double Trainer::learning_rate() const {
  return impl_->lr;
}
double Trainer::damping() const {
  return impl_->damping;
}
double Trainer::wall_seconds() const {
  return impl_->wall();
}
void Trainer::save_checkpoint(const std::string& path) const {
  impl_->save(path);
}
void Trainer::load_checkpoint(const std::string& path) {
  impl_->load(path);
}

}  // namespace fisherkit::agent
