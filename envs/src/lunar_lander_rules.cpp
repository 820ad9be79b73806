// The pure pieces of LunarLander: terrain from the height draws, the shaping potential and the
// end-of-step rule. Kept apart from the Box2D world so tests can check them for given inputs.

#include <cmath>
#include <stdexcept>
#include <string>

#include "fisherkit/envs/lunar_lander.hpp"

namespace fisherkit::envs {

LunarTerrain lunar_terrain(const std::array<double, kLunarChunks + 1>& height_draws) {
  constexpr int kChunks = kLunarChunks;
  LunarTerrain terrain;
  std::array<double, kChunks + 1> height = height_draws;
  for (int i = 0; i < kChunks; ++i) {
    terrain.chunk_x[i] = kLunarWorldWidth / (kChunks - 1) * i;
  }
  terrain.helipad_x1 = terrain.chunk_x[kChunks / 2 - 1];
  terrain.helipad_x2 = terrain.chunk_x[kChunks / 2 + 1];
  terrain.helipad_y = kLunarWorldHeight / 4;
  for (int i = kChunks / 2 - 2; i <= kChunks / 2 + 2; ++i) height[i] = terrain.helipad_y;
  for (int i = 0; i < kChunks; ++i) {
    // Python's height[i - 1] at i = 0 is height[-1], the last of the 12 draws.
    const double left = i == 0 ? height[kChunks] : height[i - 1];
    // 0.33, not 1/3: Gym's pad surface sits at 0.99·H/4, and the observation keeps H/4.
    terrain.smooth_y[i] = 0.33 * (left + height[i] + height[i + 1]);
  }
  return terrain;
}

double lunar_shaping(std::span<const double> s) {
  if (s.size() != 8) {
    throw std::invalid_argument("lunar_shaping: the observation has " + std::to_string(s.size()) +
                                " values, expected 8");
  }
  return -100 * std::sqrt(s[0] * s[0] + s[1] * s[1]) - 100 * std::sqrt(s[2] * s[2] + s[3] * s[3]) -
         100 * std::abs(s[4]) + 10 * s[6] + 10 * s[7];
}

LunarOutcome lunar_outcome(double shaped_reward, bool game_over, double s0, bool awake) {
  LunarOutcome outcome{shaped_reward, false};
  if (game_over || std::abs(s0) >= 1.0) outcome = {-100, true};
  // Checked last, as in Gym: coming to rest overrides a crash on the same step.
  if (!awake) outcome = {+100, true};
  return outcome;
}

}  // namespace fisherkit::envs
