#pragma once
// LunarLander-v2 and LunarLanderContinuous-v2 (Gym 0.26.2, G:gym/envs/box2d/lunar_lander.py) on
// Box2D 2.4.1. Every constant and quirk of the reference is kept (see
// shared/reference/envs.md §3): the 0.33 terrain factor and its wrapped first chunk, the legs'
// mismatched joint anchors, the dispersion drawn on every step, the 17-vs-14 side-engine offset,
// the boolean leg contact, "not awake" as a landing. Particles are left out: they are cosmetic
// and never touch the lander.
//
// Box2D 2.4 is not the 2.3 that Gym wraps (edge collision and the revolute joint were rewritten),
// so trajectories are statistically equivalent to Gym's, not identical. Two deliberate
// differences from gym v2, both as in Gymnasium's v3: a fresh b2World at every reset (a reused
// world makes episodes depend on the history of earlier ones), and, with wind enabled, the wind
// and torque indices drawn from the environment's own seeded engine at every reset (gym v2 drew
// them once, in the constructor, from numpy's global unseeded generator).

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fisherkit/envs/env.hpp"

namespace fisherkit::envs {

/// Gym's constructor arguments.
struct LunarLanderOptions {
  /// Continuous Box(-1, 1, (2,)) actions (LunarLanderContinuous-v2) instead of Discrete(4).
  bool continuous = false;
  /// World gravity along y in m/s²; must lie strictly inside (-12, 0), as Gym asserts.
  double gravity = -10.0;
  /// Wind force and turbulence torque while no leg touches the ground.
  bool enable_wind = false;
  /// Peak wind force in N. Gym warns outside [0, 20]; any finite value is accepted here.
  double wind_power = 15.0;
  /// Peak turbulence torque in N·m. Gym warns outside [0, 2]; any finite value is accepted.
  double turbulence_power = 1.5;
};

/// Gym's world geometry, in metres (SCALE = 30 px per metre, viewport 600 × 400 px).
inline constexpr double kLunarScale = 30.0;
inline constexpr double kLunarFps = 50.0;
inline constexpr double kLunarWorldWidth = 600.0 / kLunarScale;   // W = 20 m
inline constexpr double kLunarWorldHeight = 400.0 / kLunarScale;  // H = 13.333 m
inline constexpr int kLunarChunks = 11;

/// The moon's surface for one episode.
struct LunarTerrain {
  std::array<double, kLunarChunks> chunk_x{};   ///< 0, 2, ..., 20
  std::array<double, kLunarChunks> smooth_y{};  ///< surface height at chunk_x[i]
  double helipad_x1 = 0;                        ///< chunk_x[4] = 8
  double helipad_x2 = 0;                        ///< chunk_x[6] = 12
  double helipad_y = 0;                         ///< H/4, the height s1 is measured from
};

/// Builds the terrain from Gym's 12 height draws (each U(0, H/2)): height[3..7] are overwritten
/// with the helipad height H/4, then smooth_y[i] = 0.33·(height[i-1] + height[i] + height[i+1]),
/// where height[-1] is height[11] (Python's wrap-around index). The factor is 0.33, not 1/3, so
/// the pad surface lies at 0.99·H/4. Pure function, so it can be checked for given draws.
LunarTerrain lunar_terrain(const std::array<double, kLunarChunks + 1>& height_draws);

/// Gym's shaping potential of an observation (the 8 values in double):
/// -100·|(s0, s1)| - 100·|(s2, s3)| - 100·|s4| + 10·s6 + 10·s7.
double lunar_shaping(std::span<const double> observation);

/// The end-of-step rule: a crash (hull contact) or |s0| >= 1 ends the episode with reward -100,
/// replacing the shaped reward; then, checked last so it wins, a lander that Box2D put to sleep
/// (at rest) ends it with +100.
struct LunarOutcome {
  double reward = 0;
  bool terminated = false;
};
LunarOutcome lunar_outcome(double shaped_reward, bool game_over, double s0, bool awake);

/// One rigid body as Box2D holds it (float32 values widened to double).
struct LunarBodyState {
  double x = 0, y = 0;                ///< body origin, m
  double center_x = 0, center_y = 0;  ///< centre of mass, m
  double vx = 0, vy = 0;              ///< centre-of-mass velocity, m/s
  double angle = 0;                   ///< rad, not wrapped
  double angular_velocity = 0;        ///< rad/s
  double mass = 0;                    ///< kg
  double inertia = 0;                 ///< rotational inertia about the centre of mass, kg·m²
};

/// A leg's revolute joint (bodyA = lander, bodyB = leg), read back from Box2D.
struct LunarJointInfo {
  double local_anchor_a_x = 0, local_anchor_a_y = 0;
  double local_anchor_b_x = 0, local_anchor_b_y = 0;
  double reference_angle = 0;
  bool limit_enabled = false, motor_enabled = false;
  double lower_angle = 0, upper_angle = 0;
  double max_motor_torque = 0, motor_speed = 0;
  double joint_angle = 0;  ///< current leg angle minus lander angle minus the reference angle
};

/// One fixture of the static moon body, read back from Box2D.
struct LunarEdgeInfo {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  double friction = 0;
  bool two_sided = false;
  std::uint16_t category_bits = 0, mask_bits = 0;
};

/// Introspection of the current episode, read from the Box2D world (for tests and diagnostics).
struct LunarLanderInfo {
  LunarTerrain terrain;
  std::vector<LunarEdgeInfo> ground;  ///< in creation order: (0,0)-(W,0) first, then 10 chunks
  LunarBodyState lander;
  std::array<LunarBodyState, 2> legs;  ///< legs[0] is Gym's i = -1, legs[1] i = +1
  std::array<LunarJointInfo, 2> joints;
  std::uint16_t lander_category_bits = 0, lander_mask_bits = 0;
  double lander_friction = 0, lander_restitution = 0, lander_density = 0;
  std::array<std::uint16_t, 2> leg_category_bits{}, leg_mask_bits{};
  std::array<double, 2> leg_friction{}, leg_restitution{}, leg_density{};
  std::array<bool, 2> ground_contact{};
  bool game_over = false;
  bool awake = true;
  /// The two dispersion draws of the latest step, U(-1, 1)/SCALE each.
  std::array<double, 2> last_dispersion{};
  /// Box2D world steps since the last reset (reset itself performs one).
  int world_steps = 0;
  double gravity = 0;
  /// The wind and turbulence indices the next step will use (meaningful with enable_wind).
  long wind_index = 0, torque_index = 0;
};

class LunarLander final : public Env {
 public:
  explicit LunarLander(LunarLanderOptions options = {});
  ~LunarLander() override;
  LunarLander(LunarLander&&) noexcept;
  LunarLander& operator=(LunarLander&&) noexcept;
  LunarLander(const LunarLander&) = delete;
  LunarLander& operator=(const LunarLander&) = delete;

  /// "LunarLander-v2" or "LunarLanderContinuous-v2".
  std::string id() const override;
  int observation_size() const override { return 8; }
  /// 4 for the discrete version (0 no-op, 1 left engine, 2 main engine, 3 right engine), 0 for the
  /// continuous one (see action_bounds()).
  int num_actions() const override;
  /// [-1, 1]² for the continuous version: (main throttle, lateral); nullopt for the discrete one.
  std::optional<BoxBounds> action_bounds() const override;
  /// 1000, as registered in Gym; truncated is set on the 1000th step after reset (the reset's own
  /// physics step not counted), like Gym's TimeLimit.
  int max_episode_steps() const override { return 1000; }
  double reward_threshold() const override { return 200.0; }

  /// Builds a new world (terrain, lander with its random push, legs) and performs one physics step
  /// with the engines off, as Gym does; that step's reward is discarded. Never seeded, the
  /// environment's engine starts from seed 0.
  std::vector<float> reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  /// Discrete action in {0, 1, 2, 3}; std::invalid_argument otherwise, std::logic_error on the
  /// continuous version, before the first reset, or after the episode ended (terminated or
  /// truncated).
  StepResult step(int action) override;
  void step_into(int action, StepResult& out) override;
  /// Continuous action (main, lateral), clipped to [-1, 1] and cast to float32 as gym 0.26 does:
  /// the main engine fires for main > 0 at power (main + 1)/2, the side engines for
  /// |lateral| > 0.5 at power |lateral| in the direction of its sign. std::invalid_argument for a
  /// size other than 2 or a non-finite value; std::logic_error on the discrete version, before the
  /// first reset, or after the episode ended.
  StepResult step(const std::vector<double>& action) override;
  void step_into(const std::vector<double>& action, StepResult& out) override;

  std::vector<double> observation64() const override;
  /// The lander body's x, y (origin, m), vx, vy (m/s), angle (rad), angular velocity (rad/s).
  std::vector<double> state() const override;
  /// Always throws std::logic_error: a Box2D world cannot be set from six numbers.
  void set_state(const std::vector<double>& state) override;
  int elapsed_steps() const override;

  const LunarLanderOptions& options() const;
  /// Introspection of the current world; std::logic_error before the first reset.
  LunarLanderInfo info() const;
  /// True between a reset and the end of its episode (termination or truncation).
  bool running() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fisherkit::envs
