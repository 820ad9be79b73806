#include "fisherkit/agent/exploration.hpp"

#include "fisherkit/agent/binary_io.hpp"

#include <algorithm>
#include <stdexcept>

namespace fisherkit::agent {

EpsilonSchedule::EpsilonSchedule(Kind k, double start, double decay, double final_value,
                                 std::int64_t steps)
    : kind_(k), start_(start), decay_(decay), final_(final_value), steps_(steps), value_(start) {
  if (!(start >= 0 && start <= 1) || !(final_value >= 0 && final_value <= 1))
    throw std::invalid_argument("EpsilonSchedule: start and final must be in [0, 1]");
  if (!(decay > 0 && decay <= 1))
    throw std::invalid_argument("EpsilonSchedule: decay must be in (0, 1]");
  if (k == Kind::linear && steps < 1)
    throw std::invalid_argument("EpsilonSchedule: linear schedule needs steps >= 1");
  if (k != Kind::linear) value_ = std::max(final_, start_);
}

EpsilonSchedule EpsilonSchedule::multiplicative(double start, double decay, double floor,
                                                bool per_episode) {
  return {per_episode ? Kind::multiplicative_episode : Kind::multiplicative_step, start, decay,
          floor, 1};
}

EpsilonSchedule EpsilonSchedule::linear(double start, double final_value, std::int64_t steps) {
  return {Kind::linear, start, 1.0, final_value, steps};
}

void EpsilonSchedule::recompute_linear() {
  // Exactly the final value once the ramp is over (the formula would leave a rounding error).
  if (t_ >= steps_) {
    value_ = final_;
    return;
  }
  const double fraction = static_cast<double>(t_) / static_cast<double>(steps_);
  value_ = start_ + fraction * (final_ - start_);
}

void EpsilonSchedule::on_step() {
  ++t_;
  if (kind_ == Kind::linear)
    recompute_linear();
  else if (kind_ == Kind::multiplicative_step)
    value_ = std::max(final_, value_ * decay_);
}

void EpsilonSchedule::on_episode_end() {
  if (kind_ == Kind::multiplicative_episode) value_ = std::max(final_, value_ * decay_);
}

void EpsilonSchedule::save(std::ostream& out) const {
  binary::write<std::int32_t>(out, static_cast<std::int32_t>(kind_));
  binary::write(out, start_);
  binary::write(out, decay_);
  binary::write(out, final_);
  binary::write(out, steps_);
  binary::write(out, t_);
  binary::write(out, value_);
}

void EpsilonSchedule::load(std::istream& in) {
  const auto kind = binary::read<std::int32_t>(in, "epsilon schedule kind");
  if (kind != static_cast<std::int32_t>(kind_))
    throw std::runtime_error("checkpoint epsilon schedule is of a different kind");
  const auto start = binary::read<double>(in, "epsilon start");
  const auto decay = binary::read<double>(in, "epsilon decay");
  const auto final_value = binary::read<double>(in, "epsilon final");
  const auto steps = binary::read_counter(in, "epsilon steps");
  const auto t = binary::read_counter(in, "epsilon step count");
  const auto value = binary::read<double>(in, "epsilon value");
  // The constructor's ranges: ε outside [0, 1] or a linear ramp of no steps is no schedule.
  const auto probability = [](double p) { return p >= 0 && p <= 1; };
  if (!probability(start) || !probability(final_value) || !probability(value) ||
      !(decay > 0 && decay <= 1) || (kind_ == Kind::linear && steps < 1))
    throw std::runtime_error("checkpoint epsilon schedule is corrupt (a value out of range)");
  start_ = start;
  decay_ = decay;
  final_ = final_value;
  steps_ = steps;
  t_ = t;
  value_ = value;
}

}  // namespace fisherkit::agent
