#pragma once
// Gym's hand-written LunarLander controller (heuristic() in G:gym/envs/box2d/lunar_lander.py),
// for both action kinds. Two PD loops on the observation: one steers the angle towards a target
// that points at the pad centre (and opposes horizontal speed), one holds a hover height that
// falls with the horizontal distance to the pad; after a leg touches, it only brakes the descent.
// In Gym it usually lands; its continuous version averages about 283 per episode.

#include <span>
#include <vector>

namespace fisherkit::envs {

/// The two controller outputs before they are turned into an action.
struct LunarHeuristicTargets {
  double angle_todo = 0;  ///< > 0: turn counter-clockwise (fire the left engine)
  double hover_todo = 0;  ///< > 0: push up (fire the main engine)
};

/// The PD terms for an 8-value LunarLander observation; std::invalid_argument for another size.
LunarHeuristicTargets lunar_heuristic_targets(std::span<const float> observation);

/// Discrete action in {0, 1, 2, 3}: main engine when the hover demand dominates the angle demand
/// and exceeds 0.05, otherwise a side engine when |angle demand| > 0.05, otherwise nothing.
int lunar_heuristic_discrete(std::span<const float> observation);

/// Continuous action (main, lateral) = clip((20·hover_todo - 1, -20·angle_todo), -1, 1).
std::vector<double> lunar_heuristic_continuous(std::span<const float> observation);

}  // namespace fisherkit::envs
