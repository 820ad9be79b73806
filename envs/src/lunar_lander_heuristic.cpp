// Gym's heuristic LunarLander controller, computed in double from the float32 observation.

#include "fisherkit/envs/lunar_lander_heuristic.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fisherkit::envs {

LunarHeuristicTargets lunar_heuristic_targets(std::span<const float> observation) {
  if (observation.size() != 8) {
    throw std::invalid_argument("lunar_heuristic: the observation has " +
                                std::to_string(observation.size()) + " values, expected 8");
  }
  const auto s = [&](int i) { return static_cast<double>(observation[i]); };
  // Lean towards the pad and against the horizontal drift, but never more than 0.4 rad (22°).
  const double angle_target = std::clamp(s(0) * 0.5 + s(2) * 1.0, -0.4, 0.4);
  // Far from the pad, hover higher, so the lander does not touch down beside it.
  const double hover_target = 0.55 * std::abs(s(0));
  LunarHeuristicTargets t;
  t.angle_todo = (angle_target - s(4)) * 0.5 - s(5) * 1.0;
  t.hover_todo = (hover_target - s(1)) * 0.5 - s(3) * 0.5;
  if (s(6) != 0.0 || s(7) != 0.0) {
    // Touched down: stop steering and only soften the fall.
    t.angle_todo = 0;
    t.hover_todo = -s(3) * 0.5;
  }
  return t;
}

int lunar_heuristic_discrete(std::span<const float> observation) {
  const LunarHeuristicTargets t = lunar_heuristic_targets(observation);
  if (t.hover_todo > std::abs(t.angle_todo) && t.hover_todo > 0.05) return 2;
  if (t.angle_todo < -0.05) return 3;
  if (t.angle_todo > +0.05) return 1;
  return 0;
}

std::vector<double> lunar_heuristic_continuous(std::span<const float> observation) {
  const LunarHeuristicTargets t = lunar_heuristic_targets(observation);
  return {std::clamp(t.hover_todo * 20 - 1, -1.0, 1.0), std::clamp(-t.angle_todo * 20, -1.0, 1.0)};
}

}  // namespace fisherkit::envs
