#include "episode_loop.hpp"

#include "fisherkit/agent/td_targets.hpp"
#include "fisherkit/random/portable.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>

namespace fisherkit::agent {
namespace {

fisher::MlpSpec spec_for(const Config& c, const envs::Env& e) {
  fisher::MlpSpec s;
  s.layers.push_back(e.observation_size());
  for (int h : c.hidden_layers) s.layers.push_back(h);
  s.layers.push_back(e.num_actions());
  s.activation = fisher::activation_from_string(c.activation);
  return s;
}

std::unique_ptr<envs::Env> make_env(const Config& c) {
  auto e = envs::make(c.env);
  if (e->num_actions() < 1)
    throw std::invalid_argument("environment '" + c.env +
                                "' has continuous actions; NGDQN and DQN need discrete ones");
  return e;
}

EpsilonSchedule schedule_for(const Config& c, const envs::Env& e) {
  if (c.exploration == ExplorationKind::multiplicative)
    return EpsilonSchedule::multiplicative(c.epsilon_start, c.epsilon_decay, c.epsilon_final,
                                           c.epsilon_decay_every == DecayEvery::episode);
  // Baselines' templates: max_timesteps = max_episode_steps × episodes.
  const double max_steps = static_cast<double>(e.max_episode_steps()) * c.episodes;
  const auto steps =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(c.exploration_fraction * max_steps));
  return EpsilonSchedule::linear(c.epsilon_start, c.epsilon_final, steps);
}

}  // namespace

EpisodeLoop::EpisodeLoop(Config config)
    : cfg_((validate(config), std::move(config))),
      env_(make_env(cfg_)),
      net_(spec_for(cfg_, *env_)),
      inputs_(env_->observation_size()),
      actions_(env_->num_actions()),
      learning_start_(std::max(cfg_.learning_starts, cfg_.batch_size)),
      state_(ReplayMemory(cfg_.memory_size, inputs_), schedule_for(cfg_, *env_)),
      update_(make_update_step(cfg_, net_)),
      s_(inputs_),
      s2_(inputs_),
      state_row_(1, inputs_) {
  state_.learning_rate = cfg_.learning_rate;
  state_.damping = cfg_.damping;
  state_.explore_rng.seed(stream_seed(cfg_.seed, 2));
  state_.replay_rng.seed(stream_seed(cfg_.seed, 3));
  std::mt19937_64 init_rng(stream_seed(cfg_.seed, 1));
  state_.theta = net_.init_params(init_rng, cfg_.init);
  state_.theta_target = state_.theta;
  if (cfg_.algorithm == Algorithm::dqn)
    state_.adam.emplace(net_.num_params(),
                        AdamOptions{cfg_.adam_beta1, cfg_.adam_beta2, cfg_.adam_epsilon});
}

int EpisodeLoop::act() {
  // The coin, then (exploring) the action: fisherkit::random's portable draws.
  if (random::bernoulli(state_.explore_rng, state_.epsilon.value()))
    return static_cast<int>(random::integer(state_.explore_rng, 0, actions_));
  state_row_.row(0) = s_.transpose();
  net_.forward(state_.theta, state_row_, act_ws_);
  Eigen::Index best_action = 0;
  act_ws_.output().row(0).maxCoeff(&best_action);
  return static_cast<int>(best_action);
}

void EpisodeLoop::begin_episode() {
  if (phase_ != Phase::idle) throw std::logic_error("begin_episode: an episode is running");
  ep_iterations_ = ep_solve_seconds_ = 0;
  ep_updates_ = 0;
  ret_ = 0;
  steps_ = 0;
  const auto obs0 = env_->reset(episode_seed(cfg_.seed, state_.episodes));
  s_ = Eigen::Map<const Eigen::VectorXf>(obs0.data(), inputs_).cast<double>();
  phase_ = Phase::running;
}

bool EpisodeLoop::step() {
  if (phase_ != Phase::running)
    throw std::logic_error(phase_ == Phase::idle ? "step: no episode is running"
                                                 : "step: the episode has ended");
  TrainingState& st = state_;
  const int a = act();
  env_->step_into(a, step_result_);
  const envs::StepResult& r = step_result_;
  s2_ = Eigen::Map<const Eigen::VectorXf>(r.obs.data(), inputs_).cast<double>();
  const bool terminal = is_terminal(r.terminated, r.truncated, cfg_.bootstrap_on_truncated);
  st.memory.push(s_, a, r.reward, s2_, terminal);
  st.epsilon.on_step();
  ++st.steps;
  ret_ += r.reward;
  ++steps_;
  if (st.memory.size() >= learning_start_) {
    const UpdateStats u = update_->update(st);
    ++st.updates;
    ++ep_updates_;
    st.sums.update_seconds += u.update_seconds;
    st.sums.solve_seconds += u.solve_seconds;
    st.sums.iterations += u.iterations;
    ep_solve_seconds_ += u.solve_seconds;
    ep_iterations_ += u.iterations;
  }
  if (r.terminated || r.truncated) {
    phase_ = Phase::ended;
    return true;
  }
  s_.swap(s2_);
  return false;
}

EpisodeRecord EpisodeLoop::end_episode() {
  if (phase_ != Phase::ended)
    throw std::logic_error(phase_ == Phase::idle ? "end_episode: no episode is running"
                                                 : "end_episode: the episode has not ended");
  TrainingState& st = state_;
  st.epsilon.on_episode_end();
  EpisodeRecord rec;
  rec.episode = st.episodes;
  rec.steps = steps_;
  rec.ret = ret_;
  rec.epsilon = st.epsilon.value();
  rec.learning_rate = st.learning_rate;
  rec.damping = cfg_.algorithm == Algorithm::ngdqn ? st.damping : 0.0;
  rec.updates = ep_updates_;
  rec.solver_iterations = ep_updates_ ? ep_iterations_ / static_cast<double>(ep_updates_) : 0.0;
  rec.solve_seconds = ep_updates_ ? ep_solve_seconds_ / static_cast<double>(ep_updates_) : 0.0;
  rec.wall_seconds = st.wall.seconds();
  st.history.push_back(rec);
  best_.push(ret_);
  ++st.episodes;
  phase_ = Phase::idle;  // before the observer, which may checkpoint
  if (episode_observer_) episode_observer_(rec);
  return rec;
}

EpisodeRecord EpisodeLoop::run_episode() {
  if (phase_ == Phase::idle) begin_episode();
  if (phase_ == Phase::running)
    while (!step()) {
    }
  return end_episode();
}

void EpisodeLoop::state_restored() {
  phase_ = Phase::idle;
  best_ = BestWindowAverage(100);
  for (const auto& r : state_.history) best_.push(r.ret);
}

}  // namespace fisherkit::agent
