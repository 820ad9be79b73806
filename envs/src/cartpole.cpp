#include "fisherkit/envs/cartpole.hpp"

#include <cmath>
#include <numbers>

#include "fisherkit/random/portable.hpp"

#include "env_checks.hpp"
#include "python_square.hpp"

namespace fisherkit::envs {
namespace {

// gym 0.26.2 constants, derived the way gym derives them so every double is the same.
constexpr double kGravity = 9.8;
constexpr double kMassCart = 1.0;
constexpr double kMassPole = 0.1;
constexpr double kTotalMass = kMassPole + kMassCart;
constexpr double kLength = 0.5;  // half the pole length
constexpr double kPoleMassLength = kMassPole * kLength;
constexpr double kForceMag = 10.0;
constexpr double kTau = 0.02;
constexpr double kThetaThreshold = 12 * 2 * std::numbers::pi / 360;
constexpr double kXThreshold = 2.4;
constexpr double kResetBound = 0.05;

constexpr const char* kStateLayout = "x, x_dot, theta, theta_dot";

}  // namespace

CartPole::CartPole(Version version)
    : version_(version), limit_(version == Version::v0 ? 200 : 500) {}

std::string CartPole::id() const {
  return version_ == Version::v0 ? "CartPole-v0" : "CartPole-v1";
}

int CartPole::max_episode_steps() const {
  return version_ == Version::v0 ? 200 : 500;
}

double CartPole::reward_threshold() const {
  return version_ == Version::v0 ? 195.0 : 475.0;
}

std::vector<float> CartPole::reset(std::optional<std::uint64_t> seed) {
  if (seed) engine_.seed(*seed);
  for (double& v : state_) v = random::uniform(engine_, -kResetBound, kResetBound);
  elapsed_ = 0;
  running_ = true;
  return {static_cast<float>(state_[0]), static_cast<float>(state_[1]),
          static_cast<float>(state_[2]), static_cast<float>(state_[3])};
}

bool CartPole::advance(State& s, int action) {
  const double x = s[0], x_dot = s[1], theta = s[2], theta_dot = s[3];
  const double force = action == 1 ? kForceMag : -kForceMag;
  const double costheta = std::cos(theta);
  const double sintheta = std::sin(theta);
  // Same operation order as gym (left to right), so the results agree bit for bit.
  const double temp =
      (force + kPoleMassLength * detail::python_square(theta_dot) * sintheta) / kTotalMass;
  const double thetaacc =
      (kGravity * sintheta - costheta * temp) /
      (kLength * (4.0 / 3.0 - kMassPole * detail::python_square(costheta) / kTotalMass));
  const double xacc = temp - kPoleMassLength * thetaacc * costheta / kTotalMass;
  // Euler: every position update uses the old velocity.
  s[0] = x + kTau * x_dot;
  s[1] = x_dot + kTau * xacc;
  s[2] = theta + kTau * theta_dot;
  s[3] = theta_dot + kTau * thetaacc;
  return s[0] < -kXThreshold || s[0] > kXThreshold || s[2] < -kThetaThreshold ||
         s[2] > kThetaThreshold;
}

void CartPole::require_running(int action) const {
  if (action != 0 && action != 1) detail::throw_invalid_action(id(), action, 2);
  if (!running_) detail::throw_not_running(id(), elapsed_);
}

void CartPole::step_into(int action, StepResult& out) {
  require_running(action);
  out.terminated = advance(state_, action);
  // Gym pays 1.0 on every step, the terminating one included.
  out.reward = 1.0;
  ++elapsed_;
  out.truncated = elapsed_ >= limit_;
  running_ = !(out.terminated || out.truncated);
  out.obs.resize(4);
  for (int i = 0; i < 4; ++i) out.obs[i] = static_cast<float>(state_[i]);
}

StepResult CartPole::step(int action) {
  StepResult out;
  step_into(action, out);
  return out;
}

StepResult CartPole::step(const std::vector<double>& /*action*/) {
  detail::throw_continuous_on_discrete(id());
}

std::vector<double> CartPole::observation64() const {
  return {state_.begin(), state_.end()};
}

std::vector<double> CartPole::state() const {
  return {state_.begin(), state_.end()};
}

void CartPole::set_state(const std::vector<double>& state) {
  detail::check_state(id(), state, 4, kStateLayout);
  for (int i = 0; i < 4; ++i) state_[i] = state[i];
  elapsed_ = 0;
  running_ = true;
}

}  // namespace fisherkit::envs
