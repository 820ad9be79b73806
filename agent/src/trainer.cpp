// The Trainer facade: the episode loop (episode_loop.hpp) with its update step
// (natural_gradient_step.hpp, dqn_step.hpp) and the checkpoint serializer (checkpoint.hpp).

#include "fisherkit/agent/trainer.hpp"

#include "checkpoint.hpp"
#include "episode_loop.hpp"

#include <stdexcept>

namespace fisherkit::agent {

TrainingFault::TrainingFault(const std::string& what, std::int64_t update, std::int64_t episode)
    : std::runtime_error(what + " (update " + std::to_string(update) + ", episode " +
                         std::to_string(episode) + ")"),
      update_(update),
      episode_(episode) {}

struct Trainer::Impl {
  explicit Impl(Config c) : loop(std::move(c)) {}
  EpisodeLoop loop;
};

Trainer::Trainer(Config config) : impl_(std::make_unique<Impl>(std::move(config))) {}
Trainer::~Trainer() = default;

const Config& Trainer::config() const {
  return impl_->loop.config();
}
void Trainer::set_update_observer(UpdateObserver o) {
  impl_->loop.set_update_observer(std::move(o));
}
void Trainer::set_episode_observer(EpisodeObserver o) {
  impl_->loop.set_episode_observer(std::move(o));
}
EpisodeRecord Trainer::run_episode() {
  return impl_->loop.run_episode();
}
void Trainer::run(std::int64_t episodes) {
  while (impl_->loop.state().episodes < episodes) impl_->loop.run_episode();
}
void Trainer::begin_episode() {
  impl_->loop.begin_episode();
}
bool Trainer::step() {
  return impl_->loop.step();
}
EpisodeRecord Trainer::end_episode() {
  return impl_->loop.end_episode();
}
bool Trainer::in_episode() const {
  return impl_->loop.in_episode();
}
std::int64_t Trainer::episodes_done() const {
  return impl_->loop.state().episodes;
}
std::int64_t Trainer::total_steps() const {
  return impl_->loop.state().steps;
}
std::int64_t Trainer::updates() const {
  return impl_->loop.state().updates;
}
const std::vector<EpisodeRecord>& Trainer::history() const {
  return impl_->loop.state().history;
}
std::optional<double> Trainer::best_100() const {
  return impl_->loop.best_100();
}
UpdateTiming Trainer::timing() const {
  const TrainingState& s = impl_->loop.state();
  UpdateTiming t;
  t.updates = s.updates;
  if (t.updates > 0) {
    const double n = static_cast<double>(t.updates);
    t.mean_update_seconds = s.sums.update_seconds / n;
    t.mean_solve_seconds = s.sums.solve_seconds / n;
    t.mean_solver_iterations = s.sums.iterations / n;
  }
  return t;
}
const fisher::Mlp& Trainer::network() const {
  return impl_->loop.network();
}
const Eigen::VectorXd& Trainer::parameters() const {
  return impl_->loop.state().theta;
}
double Trainer::epsilon() const {
  return impl_->loop.state().epsilon.value();
}
double Trainer::learning_rate() const {
  return impl_->loop.state().learning_rate;
}
double Trainer::damping() const {
  return impl_->loop.state().damping;
}
double Trainer::wall_seconds() const {
  return impl_->loop.state().wall.seconds();
}
void Trainer::save_checkpoint(const std::string& path) const {
  if (impl_->loop.in_episode())
    throw std::logic_error(
        "save_checkpoint: a checkpoint holds whole episodes, and one is running");
  write_checkpoint(path, impl_->loop.config(), impl_->loop.state());
}
void Trainer::load_checkpoint(const std::string& path) {
  read_checkpoint(path, impl_->loop.config(), impl_->loop.network().outputs(), impl_->loop.state());
  impl_->loop.state_restored();
}

}  // namespace fisherkit::agent
