#include "fisherkit/envs/acrobot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fisherkit/random/portable.hpp"

#include "env_checks.hpp"
#include "python_square.hpp"

namespace fisherkit::envs {
namespace {

using detail::python_square;
constexpr double pi = std::numbers::pi;

// gym 0.26.2 constants.
constexpr double kDt = 0.2;
constexpr double kLinkLength1 = 1.0;
constexpr double kLinkMass1 = 1.0;
constexpr double kLinkMass2 = 1.0;
constexpr double kLinkComPos1 = 0.5;
constexpr double kLinkComPos2 = 0.5;
constexpr double kLinkMoi = 1.0;
constexpr double kGravity = 9.8;
constexpr double kMaxVel1 = 4 * pi;
constexpr double kMaxVel2 = 9 * pi;
constexpr double kAvailTorque[3] = {-1.0, 0.0, +1.0};
constexpr double kResetBound = 0.1;

constexpr const char* kStateLayout = "theta1, theta2, dtheta1, dtheta2";

// The state augmented with the torque, whose derivative is 0 (gym's s_augmented).
using Augmented = std::array<double, 5>;

// gym's _dsdt, "book" variant, with gym's operation order.
Augmented dsdt(const Augmented& s) {
  const double m1 = kLinkMass1, m2 = kLinkMass2, l1 = kLinkLength1;
  const double lc1 = kLinkComPos1, lc2 = kLinkComPos2, I1 = kLinkMoi, I2 = kLinkMoi;
  const double g = kGravity;
  const double a = s[4];
  const double theta1 = s[0], theta2 = s[1], dtheta1 = s[2], dtheta2 = s[3];
  const double d1 =
      m1 * python_square(lc1) +
      m2 * (python_square(l1) + python_square(lc2) + 2 * l1 * lc2 * std::cos(theta2)) + I1 + I2;
  const double d2 = m2 * (python_square(lc2) + l1 * lc2 * std::cos(theta2)) + I2;
  // cos(x - pi/2), not sin(x): at rest it is ~6e-17, not 0, and gym's trajectories keep that.
  const double phi2 = m2 * lc2 * g * std::cos(theta1 + theta2 - pi / 2.0);
  const double phi1 = -m2 * l1 * lc2 * python_square(dtheta2) * std::sin(theta2) -
                      2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * std::sin(theta2) +
                      (m1 * lc1 + m2 * l1) * g * std::cos(theta1 - pi / 2) + phi2;
  const double ddtheta2 =
      (a + d2 / d1 * phi1 - m2 * l1 * lc2 * python_square(dtheta1) * std::sin(theta2) - phi2) /
      (m2 * python_square(lc2) + I2 - python_square(d2) / d1);
  const double ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
  return {dtheta1, dtheta2, ddtheta1, ddtheta2, 0.0};
}

// y + h * k, component-wise (numpy's y0 + dt2 * k1).
Augmented axpy(const Augmented& y, double h, const Augmented& k) {
  Augmented r;
  for (int i = 0; i < 5; ++i) r[i] = y[i] + h * k[i];
  return r;
}

// gym's wrap(x, -pi, pi).
double wrap(double x) {
  const double m = -pi, M = pi, diff = M - m;
  while (x > M) x = x - diff;
  while (x < m) x = x + diff;
  return x;
}

// gym's bound(x, m, M) = min(max(x, m), M).
double bound(double x, double m, double M) {
  return std::min(std::max(x, m), M);
}

}  // namespace

bool Acrobot::advance(State& s, int action) {
  const Augmented y0 = {s[0], s[1], s[2], s[3], kAvailTorque[action]};
  // gym's rk4(derivs, y0, [0, dt]): a single step with h = t[1] - t[0].
  const double dt = kDt - 0.0;
  const double dt2 = dt / 2.0;
  const Augmented k1 = dsdt(y0);
  const Augmented k2 = dsdt(axpy(y0, dt2, k1));
  const Augmented k3 = dsdt(axpy(y0, dt2, k2));
  const Augmented k4 = dsdt(axpy(y0, dt, k3));
  const double h6 = dt / 6.0;
  for (int i = 0; i < 4; ++i) s[i] = y0[i] + h6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  s[0] = wrap(s[0]);
  s[1] = wrap(s[1]);
  s[2] = bound(s[2], -kMaxVel1, kMaxVel1);
  s[3] = bound(s[3], -kMaxVel2, kMaxVel2);
  return -std::cos(s[0]) - std::cos(s[1] + s[0]) > 1.0;
}

std::vector<float> Acrobot::reset(std::optional<std::uint64_t> seed) {
  if (seed) engine_.seed(*seed);
  // Gym draws in float64 and stores the state as float32 (promoted back in the first step).
  for (double& v : state_)
    v = static_cast<float>(random::uniform(engine_, -kResetBound, kResetBound));
  elapsed_ = 0;
  running_ = true;
  std::vector<float> obs;
  write_observation(obs);
  return obs;
}

void Acrobot::step_into(int action, StepResult& out) {
  if (action < 0 || action > 2) detail::throw_invalid_action(id(), action, 3);
  if (!running_) detail::throw_not_running(id(), elapsed_);
  out.terminated = advance(state_, action);
  out.reward = out.terminated ? 0.0 : -1.0;
  ++elapsed_;
  out.truncated = elapsed_ >= max_episode_steps();
  running_ = !(out.terminated || out.truncated);
  write_observation(out.obs);
}

StepResult Acrobot::step(int action) {
  StepResult out;
  step_into(action, out);
  return out;
}

StepResult Acrobot::step(const std::vector<double>& /*action*/) {
  detail::throw_continuous_on_discrete(id());
}

std::vector<double> Acrobot::observation64() const {
  return {std::cos(state_[0]), std::sin(state_[0]), std::cos(state_[1]),
          std::sin(state_[1]), state_[2],           state_[3]};
}

void Acrobot::write_observation(std::vector<float>& obs) const {
  obs.resize(6);
  obs[0] = static_cast<float>(std::cos(state_[0]));
  obs[1] = static_cast<float>(std::sin(state_[0]));
  obs[2] = static_cast<float>(std::cos(state_[1]));
  obs[3] = static_cast<float>(std::sin(state_[1]));
  obs[4] = static_cast<float>(state_[2]);
  obs[5] = static_cast<float>(state_[3]);
}

std::vector<double> Acrobot::state() const {
  return {state_.begin(), state_.end()};
}

void Acrobot::set_state(const std::vector<double>& state) {
  detail::check_state(id(), state, 4, kStateLayout);
  for (int i = 0; i < 4; ++i) state_[i] = state[i];
  elapsed_ = 0;
  running_ = true;
}

}  // namespace fisherkit::envs
