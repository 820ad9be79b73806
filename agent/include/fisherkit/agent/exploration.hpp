#pragma once
// ε-greedy schedules: the paper's multiplicative decay (NGDQN, ε ← max(floor, 0.995 ε) per step
// or per episode) and Baselines' LinearSchedule (DQN).

#include <cstdint>
#include <iosfwd>

namespace fisherkit::agent {

class EpsilonSchedule {
 public:
  /// ε₀ = start; after each decay event ε ← max(floor, decay·ε). Events are steps, or episode ends
  /// when per_episode.
  static EpsilonSchedule multiplicative(double start, double decay, double floor, bool per_episode);
  /// Baselines: ε(t) = start + min(t / steps, 1)·(final − start), t = environment steps taken.
  static EpsilonSchedule linear(double start, double final_value, std::int64_t steps);

  /// The ε the next action uses.
  double value() const { return value_; }
  /// Call after every environment step.
  void on_step();
  /// Call after every episode end.
  void on_episode_end();

  void save(std::ostream& out) const;
  /// Restores what save() wrote; std::runtime_error for a schedule of another kind, values the
  /// constructor would refuse, a negative step count or a short stream.
  void load(std::istream& in);

 private:
  enum class Kind : std::int32_t { multiplicative_step, multiplicative_episode, linear };
  EpsilonSchedule(Kind k, double start, double decay, double final_value, std::int64_t steps);
  void recompute_linear();

  Kind kind_;
  double start_, decay_, final_;
  std::int64_t steps_;
  std::int64_t t_ = 0;
  double value_;
};

}  // namespace fisherkit::agent
