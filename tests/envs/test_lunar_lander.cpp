// LunarLander's analytic invariants (shared/reference/envs.md §3.6): the pieces that must hold
// whatever the Box2D version: terrain from given draws, the shaping and end-of-step rules, the
// world as built (masses, collision bits, joints, edges), reset performing one physics step,
// the engine impulses (through momentum balance of the lander + legs system) and the fuel costs.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "fisherkit/envs/lunar_lander.hpp"

namespace fisherkit::envs {
namespace {

constexpr double kW = kLunarWorldWidth;
constexpr double kH = kLunarWorldHeight;
constexpr double kDt = 1.0 / kLunarFps;
constexpr double kLanderMass = 5.0 * 867.0 / (30.0 * 30.0);  // density 5 × 867 px² = 4.8167 kg
constexpr double kLegMass = 1.0 * (4.0 / 30.0) * (16.0 / 30.0);  // density 1 × 4×16 px² = 0.0711 kg

// ---------------------------------------------------------------------------------------------
// Terrain, shaping and end-of-step rule: pure functions.

TEST(LunarTerrain, ChunksAreEvenlySpacedAndThePadSpansChunks4To6) {
  const LunarTerrain t = lunar_terrain({});
  for (int i = 0; i < kLunarChunks; ++i) EXPECT_DOUBLE_EQ(t.chunk_x[i], 2.0 * i);
  EXPECT_DOUBLE_EQ(t.helipad_x1, 8.0);
  EXPECT_DOUBLE_EQ(t.helipad_x2, 12.0);
  EXPECT_DOUBLE_EQ(t.helipad_y, kH / 4);
}

TEST(LunarTerrain, SmoothsWithFactor033AndWrapsHeightMinusOneToHeight11) {
  std::array<double, kLunarChunks + 1> h{};
  for (int k = 0; k <= kLunarChunks; ++k) h[k] = 0.5 * k;  // 0, 0.5, ..., 5.5
  const LunarTerrain t = lunar_terrain(h);
  const double pad = kH / 4;
  // i = 0 uses Python's height[-1] = height[11] = 5.5.
  EXPECT_DOUBLE_EQ(t.smooth_y[0], 0.33 * (5.5 + 0.0 + 0.5));
  EXPECT_DOUBLE_EQ(t.smooth_y[1], 0.33 * (0.0 + 0.5 + 1.0));
  // height[3..7] are overwritten by the pad height.
  EXPECT_DOUBLE_EQ(t.smooth_y[2], 0.33 * (0.5 + 1.0 + pad));
  EXPECT_DOUBLE_EQ(t.smooth_y[3], 0.33 * (1.0 + pad + pad));
  for (int i = 4; i <= 6; ++i) EXPECT_DOUBLE_EQ(t.smooth_y[i], 0.33 * (3 * pad)) << i;
  EXPECT_DOUBLE_EQ(t.smooth_y[7], 0.33 * (pad + pad + 4.0));
  EXPECT_DOUBLE_EQ(t.smooth_y[8], 0.33 * (pad + 4.0 + 4.5));
  EXPECT_DOUBLE_EQ(t.smooth_y[10], 0.33 * (4.5 + 5.0 + 5.5));
}

TEST(LunarTerrain, ThePadSurfaceLiesAt099TimesHelipadY) {
  const LunarTerrain t = lunar_terrain({});
  EXPECT_NEAR(t.smooth_y[5], 0.99 * kH / 4, 1e-12);
  EXPECT_LT(t.smooth_y[5], t.helipad_y);  // 3.3 m, below the 3.333 m that s1 is measured from
}

TEST(LunarShaping, IsMinusDistanceSpeedAndTiltPlusTenPerLeg) {
  const std::vector<double> s{0.6, 0.8, 0.3, -0.4, -0.5, 9.0, 1.0, 0.0};
  EXPECT_NEAR(lunar_shaping(s), -100 * 1.0 - 100 * 0.5 - 100 * 0.5 + 10, 1e-12);
  const std::vector<double> both{0, 0, 0, 0, 0, 0, 1, 1};
  EXPECT_DOUBLE_EQ(lunar_shaping(both), 20.0);
  EXPECT_THROW(lunar_shaping(std::vector<double>(7, 0.0)), std::invalid_argument);
}

TEST(LunarOutcome, KeepsTheShapedRewardWhileFlying) {
  const LunarOutcome o = lunar_outcome(3.5, false, 0.99, true);
  EXPECT_FALSE(o.terminated);
  EXPECT_DOUBLE_EQ(o.reward, 3.5);
}

TEST(LunarOutcome, CrashOrLeavingTheScreenReplacesTheRewardByMinus100) {
  for (const auto& [game_over, s0] : std::vector<std::pair<bool, double>>{
           {true, 0.0}, {false, 1.0}, {false, -1.0}, {false, 1.7}}) {
    const LunarOutcome o = lunar_outcome(42.0, game_over, s0, true);
    EXPECT_TRUE(o.terminated) << game_over << " " << s0;
    EXPECT_DOUBLE_EQ(o.reward, -100.0);
  }
}

TEST(LunarOutcome, ComingToRestWinsOverACrashOnTheSameStep) {
  const LunarOutcome rest = lunar_outcome(-3.0, false, 0.1, false);
  EXPECT_TRUE(rest.terminated);
  EXPECT_DOUBLE_EQ(rest.reward, 100.0);
  const LunarOutcome both = lunar_outcome(-3.0, true, 1.2, false);
  EXPECT_TRUE(both.terminated);
  EXPECT_DOUBLE_EQ(both.reward, 100.0);
}

// ---------------------------------------------------------------------------------------------
// The world as built by reset().

class LunarWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    env_.reset(7);
    info_ = env_.info();
  }
  LunarLander env_;
  LunarLanderInfo info_;
};

TEST_F(LunarWorld, LanderAndLegMassesFollowFromPolygonAreaAndDensity) {
  EXPECT_NEAR(info_.lander.mass, 4.8167, 1e-4);
  EXPECT_NEAR(info_.lander.mass, kLanderMass, 1e-5);
  EXPECT_NEAR(info_.lander_density, 5.0, 0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(info_.legs[k].mass, 0.0711, 1e-4) << k;
    EXPECT_NEAR(info_.legs[k].mass, kLegMass, 1e-6) << k;
    EXPECT_DOUBLE_EQ(info_.leg_density[k], 1.0);
  }
}

TEST_F(LunarWorld, FrictionAndRestitutionAreGyms) {
  EXPECT_NEAR(info_.lander_friction, 0.1, 1e-7);
  EXPECT_DOUBLE_EQ(info_.lander_restitution, 0.0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(info_.leg_friction[k], 0.2, 1e-7);  // Box2D's default: Gym sets none
    EXPECT_DOUBLE_EQ(info_.leg_restitution[k], 0.0);
  }
}

TEST_F(LunarWorld, LanderAndLegsCollideOnlyWithTheGround) {
  EXPECT_EQ(info_.lander_category_bits, 0x0010);
  EXPECT_EQ(info_.lander_mask_bits, 0x0001);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(info_.leg_category_bits[k], 0x0020);
    EXPECT_EQ(info_.leg_mask_bits[k], 0x0001);
  }
  for (const LunarEdgeInfo& e : info_.ground) {
    EXPECT_EQ(e.category_bits, 0x0001);
    EXPECT_EQ(e.mask_bits, 0xFFFF);
  }
}

TEST_F(LunarWorld, GroundIsTheFlatBaseEdgeThenTenTwoSidedChunkEdges) {
  ASSERT_EQ(info_.ground.size(), 11u);
  const LunarEdgeInfo& base = info_.ground[0];
  EXPECT_DOUBLE_EQ(base.x1, 0.0);
  EXPECT_DOUBLE_EQ(base.y1, 0.0);
  EXPECT_DOUBLE_EQ(base.x2, kW);
  EXPECT_DOUBLE_EQ(base.y2, 0.0);
  EXPECT_NEAR(base.friction, 0.2, 1e-7);  // default fixture settings
  EXPECT_TRUE(base.two_sided);
  const LunarTerrain& t = info_.terrain;
  for (int i = 0; i < kLunarChunks - 1; ++i) {
    const LunarEdgeInfo& e = info_.ground[i + 1];
    EXPECT_NEAR(e.x1, t.chunk_x[i], 1e-6) << i;
    EXPECT_NEAR(e.y1, t.smooth_y[i], 1e-6) << i;
    EXPECT_NEAR(e.x2, t.chunk_x[i + 1], 1e-6) << i;
    EXPECT_NEAR(e.y2, t.smooth_y[i + 1], 1e-6) << i;
    EXPECT_NEAR(e.friction, 0.1, 1e-7) << i;
    EXPECT_TRUE(e.two_sided) << i;
  }
}

TEST_F(LunarWorld, TerrainHeightsComeFromUniformDrawsBelowHalfTheScreen) {
  const LunarTerrain& t = info_.terrain;
  for (int i = 0; i < kLunarChunks; ++i) {
    EXPECT_GE(t.smooth_y[i], 0.0) << i;
    EXPECT_LE(t.smooth_y[i], 0.99 * kH / 2) << i;
  }
  for (int i = 4; i <= 6; ++i) EXPECT_NEAR(t.smooth_y[i], 0.99 * kH / 4, 1e-12);
}

TEST_F(LunarWorld, LegJointsHaveMismatchedAnchorsLimitsAndASpringMotor) {
  // legs[0] is Gym's i = -1, legs[1] is i = +1.
  const double sign[2] = {-1, +1};
  for (int k = 0; k < 2; ++k) {
    const LunarJointInfo& j = info_.joints[k];
    SCOPED_TRACE(k);
    EXPECT_DOUBLE_EQ(j.local_anchor_a_x, 0.0);
    EXPECT_DOUBLE_EQ(j.local_anchor_a_y, 0.0);
    EXPECT_NEAR(j.local_anchor_b_x, sign[k] * 20.0 / 30.0, 1e-7);
    EXPECT_NEAR(j.local_anchor_b_y, 18.0 / 30.0, 1e-7);
    EXPECT_DOUBLE_EQ(j.reference_angle, 0.0);
    EXPECT_TRUE(j.limit_enabled);
    EXPECT_TRUE(j.motor_enabled);
    EXPECT_NEAR(j.max_motor_torque, 40.0, 0);
    EXPECT_NEAR(j.motor_speed, 0.3 * sign[k], 1e-7);
  }
  EXPECT_NEAR(info_.joints[0].lower_angle, 0.4, 1e-7);
  EXPECT_NEAR(info_.joints[0].upper_angle, 0.9, 1e-7);
  EXPECT_NEAR(info_.joints[1].lower_angle, -0.9, 1e-7);
  EXPECT_NEAR(info_.joints[1].upper_angle, -0.4, 1e-7);
}

TEST_F(LunarWorld, LegsStartOutsideTheirLimitsAndArePulledIntoPlace) {
  // The legs are created at angles -/+0.05, i.e. joint angles -/+0.05, far outside [0.4, 0.9] and
  // [-0.9, -0.4], with the leg anchors 0.6 m off. The reset's step pulls them inside the limits;
  // then the motors turn them at 0.3 rad/s until they rest against the limit (within Box2D's 2°
  // angular slop), legs[0] on the +x side, both anchors coinciding.
  EXPECT_GT(info_.joints[0].joint_angle, 0.4);
  EXPECT_LT(info_.joints[0].joint_angle, 0.9);
  EXPECT_GT(info_.joints[1].joint_angle, -0.9);
  EXPECT_LT(info_.joints[1].joint_angle, -0.4);
  env_.step(0);
  const LunarLanderInfo next = env_.info();
  EXPECT_NEAR(next.joints[0].joint_angle - info_.joints[0].joint_angle, -0.3 / kLunarFps, 1e-3);
  EXPECT_NEAR(next.joints[1].joint_angle - info_.joints[1].joint_angle, +0.3 / kLunarFps, 1e-3);
  for (int t = 0; t < 40; ++t) env_.step(0);
  const LunarLanderInfo settled = env_.info();
  EXPECT_NEAR(settled.joints[0].joint_angle, 0.4, 0.035);
  EXPECT_NEAR(settled.joints[1].joint_angle, -0.4, 0.035);
  EXPECT_GT(settled.legs[0].x, settled.lander.x);
  EXPECT_LT(settled.legs[1].x, settled.lander.x);
  const double sign[2] = {-1, +1};
  for (int k = 0; k < 2; ++k) {
    const LunarBodyState& leg = settled.legs[k];
    const double bx = sign[k] * 20.0 / 30.0, by = 18.0 / 30.0;
    const double ax = leg.x + std::cos(leg.angle) * bx - std::sin(leg.angle) * by;
    const double ay = leg.y + std::sin(leg.angle) * bx + std::cos(leg.angle) * by;
    EXPECT_NEAR(ax, settled.lander.x, 0.01) << k;
    EXPECT_NEAR(ay, settled.lander.y, 0.01) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// reset(): one physics step with the random push.

TEST(LunarReset, PerformsExactlyOnePhysicsStepThatIsNotCounted) {
  LunarLander env;
  env.reset(1);
  EXPECT_EQ(env.info().world_steps, 1);
  EXPECT_EQ(env.elapsed_steps(), 0);
  env.step(0);
  EXPECT_EQ(env.info().world_steps, 2);
  EXPECT_EQ(env.elapsed_steps(), 1);
}

TEST(LunarReset, TheFirstObservationIsNearTheTopAndAtRestApartFromThePush) {
  LunarLander env;
  double max_abs_s2 = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const std::vector<float> obs = env.reset(seed);
    ASSERT_EQ(obs.size(), 8u);
    // y = 13.333 moved by one step: (13.333 - 3.933)/6.667 = 1.41.
    EXPECT_NEAR(obs[1], (kH - (kH / 4 + 18.0 / 30.0)) / (kH / 2), 0.03) << seed;
    EXPECT_NEAR(obs[0], 0.0, 0.01) << seed;
    // |vx| <= 1000/4.82 × 0.02 = 4.15 m/s, so |s2| <= 0.83 (the coupled legs take a little).
    EXPECT_LE(std::abs(obs[2]), 0.831) << seed;
    // vy = Fy/m·dt - g·dt in [-4.35, 3.95] m/s.
    EXPECT_LE(std::abs(obs[3]), 0.59) << seed;
    EXPECT_EQ(obs[6], 0.0f);
    EXPECT_EQ(obs[7], 0.0f);
    max_abs_s2 = std::max(max_abs_s2, static_cast<double>(std::abs(obs[2])));
  }
  EXPECT_GT(max_abs_s2, 0.6);  // the push really is U(-1000, 1000) N
}

TEST(LunarReset, ThePushIsAForceActingDuringTheResetStepOnly) {
  LunarLander env;
  env.reset(11);
  for (int t = 0; t < 25; ++t) env.step(0);  // let the legs reach their limits
  for (int t = 0; t < 5; ++t) {
    const std::vector<double> before = env.state();
    env.step(0);
    const std::vector<double> after = env.state();
    EXPECT_NEAR(after[2] - before[2], 0.0, 0.01) << t;          // no lasting horizontal force
    EXPECT_NEAR(after[3] - before[3], -10.0 * kDt, 0.01) << t;  // free fall
  }
}

TEST(LunarReset, ObservationIsGymsScalingOfTheLanderState) {
  LunarLander env;
  const std::vector<float> obs32 = env.reset(5);
  for (int t = 0; t < 3; ++t) env.step(2);
  const std::vector<double> s = env.state();
  const std::vector<double> o = env.observation64();
  const LunarLanderInfo info = env.info();
  EXPECT_DOUBLE_EQ(o[0], (s[0] - kW / 2) / (kW / 2));
  EXPECT_DOUBLE_EQ(o[1], (s[1] - (info.terrain.helipad_y + 18.0 / 30.0)) / (kH / 2));
  EXPECT_DOUBLE_EQ(o[2], s[2] * (kW / 2) / kLunarFps);
  EXPECT_DOUBLE_EQ(o[3], s[3] * (kH / 2) / kLunarFps);
  EXPECT_DOUBLE_EQ(o[4], s[4]);
  EXPECT_DOUBLE_EQ(o[5], 20.0 * s[5] / kLunarFps);
  EXPECT_EQ(s[0], info.lander.x);
  EXPECT_EQ(s[1], info.lander.y);
  EXPECT_EQ(s[2], info.lander.vx);
  EXPECT_EQ(s[3], info.lander.vy);
  EXPECT_EQ(s[4], info.lander.angle);
  EXPECT_EQ(s[5], info.lander.angular_velocity);
  // Box2D's float32 values widened to double: the state is exactly representable in float.
  for (double v : s) EXPECT_EQ(static_cast<double>(static_cast<float>(v)), v);
  ASSERT_EQ(obs32.size(), 8u);
}

// ---------------------------------------------------------------------------------------------
// Engines. Joint impulses are equal and opposite, so the momentum of the lander + legs system
// changes by exactly the engine impulse plus gravity (up to float32 rounding), and its angular
// momentum about a fixed point by the impulse's moment about that point.

struct Momentum {
  double px = 0, py = 0, l = 0;
};

Momentum system_momentum(const LunarLanderInfo& info, double qx, double qy) {
  Momentum m;
  for (const LunarBodyState* b : {&info.lander, &info.legs[0], &info.legs[1]}) {
    m.px += b->mass * b->vx;
    m.py += b->mass * b->vy;
    m.l += b->inertia * b->angular_velocity +
           b->mass * ((b->center_x - qx) * b->vy - (b->center_y - qy) * b->vx);
  }
  return m;
}

struct EngineImpulse {
  double jx = 0, jy = 0;  // impulse on the lander
  double px = 0, py = 0;  // point of application
};

// envs.md §3.4 with the dispersion (d0, d1) of the step and the lander pose before it.
EngineImpulse main_engine(double x, double y, double angle, double d0, double d1, double power) {
  const double tip[2] = {std::sin(angle), std::cos(angle)};
  const double side[2] = {-tip[1], tip[0]};
  const double ox = tip[0] * (4 / 30.0 + 2 * d0) + side[0] * d1;
  const double oy = -tip[1] * (4 / 30.0 + 2 * d0) - side[1] * d1;
  return {-ox * 13.0 * power, -oy * 13.0 * power, x + ox, y + oy};
}

EngineImpulse side_engine(double x, double y, double angle, double d0, double d1, double direction,
                          double power) {
  const double tip[2] = {std::sin(angle), std::cos(angle)};
  const double side[2] = {-tip[1], tip[0]};
  const double lever = 3 * d1 + direction * 12.0 / 30.0;
  const double ox = tip[0] * d0 + side[0] * lever;
  const double oy = -tip[1] * d0 - side[1] * lever;
  return {-ox * 0.6 * power, -oy * 0.6 * power, x + ox - tip[0] * 17 / 30.0,
          y + oy + tip[1] * 14 / 30.0};
}

// Steps the env once and checks the momentum balance against the expected impulse.
void expect_impulse_balance(LunarLander& env, int action, double tol_linear, double tol_angular) {
  const LunarLanderInfo before = env.info();
  const std::vector<double> s = env.state();
  const double qx = s[0], qy = s[1];
  env.step(action);
  const LunarLanderInfo after = env.info();
  ASSERT_FALSE(after.ground_contact[0] || after.ground_contact[1] || after.game_over);
  const auto [d0, d1] = after.last_dispersion;
  EngineImpulse j;
  if (action == 2) j = main_engine(s[0], s[1], s[4], d0, d1, 1.0);
  if (action == 1 || action == 3) j = side_engine(s[0], s[1], s[4], d0, d1, action - 2, 1.0);
  const double total_mass = before.lander.mass + before.legs[0].mass + before.legs[1].mass;
  double gravity_moment = 0;
  for (const LunarBodyState* b : {&before.lander, &before.legs[0], &before.legs[1]}) {
    gravity_moment += b->mass * (b->center_x - qx) * (-10.0 * kDt);
  }
  const Momentum m0 = system_momentum(before, qx, qy);
  const Momentum m1 = system_momentum(after, qx, qy);
  EXPECT_NEAR(m1.px - m0.px, j.jx, tol_linear);
  EXPECT_NEAR(m1.py - m0.py, j.jy - total_mass * 10.0 * kDt, tol_linear);
  EXPECT_NEAR(m1.l - m0.l, (j.px - qx) * j.jy - (j.py - qy) * j.jx + gravity_moment, tol_angular);
}

TEST(LunarEngines, MainEngineImpulseIs13TimesTheDispersedOffset) {
  LunarLander env;
  env.reset(3);
  for (int t = 0; t < 30; ++t) env.step(0);  // legs settled, still high in the sky
  for (int t = 0; t < 10; ++t) {
    SCOPED_TRACE(t);
    expect_impulse_balance(env, 2, 1e-4, 5e-5);
  }
}

TEST(LunarEngines, SideEngineImpulseAndItsOrientationDependentThrustPoint) {
  LunarLander env;
  env.reset(3);
  for (int t = 0; t < 30; ++t) env.step(0);
  // Tilt the lander well past 0.3 rad with the left engine, where the 17-vs-14 offsets of the
  // thrust point change its moment by ~5e-3 (compared with the 1e-3 tolerance).
  for (int t = 0; t < 20; ++t) {
    SCOPED_TRACE(t);
    expect_impulse_balance(env, 1, 1e-4, 1e-3);
  }
  ASSERT_GT(env.state()[4], 0.3);
  for (int t = 0; t < 10; ++t) {
    SCOPED_TRACE(t);
    expect_impulse_balance(env, 3, 1e-4, 1e-3);
  }
}

TEST(LunarEngines, MainEngineDeltaVIsAbout13Times4Over30PerMassPlusGravity) {
  // For an upright free-falling lander the main engine adds 13·(4/30 + 2·d0)/m per step, on
  // average 13·(4/30)/m = 0.36 m/s, less gravity's 0.2 m/s. Once the legs rest against their
  // limits they move with the hull, so m is the whole 4.96 kg.
  LunarLander env;
  env.reset(3);
  for (int t = 0; t < 30; ++t) env.step(0);
  const LunarLanderInfo info = env.info();
  const double total_mass = info.lander.mass + info.legs[0].mass + info.legs[1].mass;
  double sum_dv = 0, sum_expected = 0;
  const int n = 10;
  for (int t = 0; t < n; ++t) {
    const double vy = env.state()[3];
    env.step(2);
    const double d0 = env.info().last_dispersion[0];
    const double dv = env.state()[3] - vy;
    EXPECT_NEAR(dv, 13.0 * (4 / 30.0 + 2 * d0) / total_mass - 10.0 * kDt, 0.005) << t;
    sum_dv += dv;
    sum_expected += 13.0 * (4 / 30.0 + 2 * d0);
  }
  // Averaged over the steps the dispersion term shrinks; the figure of envs.md §3.6.
  EXPECT_NEAR(sum_dv / n, 13.0 * (4 / 30.0) / kLanderMass - 10.0 * kDt, 0.06);
  EXPECT_NEAR(sum_dv / n, sum_expected / n / total_mass - 10.0 * kDt, 0.002);
}

TEST(LunarEngines, DispersionIsDrawnOnEveryStepWhateverTheAction) {
  LunarLander quiet, busy;
  quiet.reset(21);
  busy.reset(21);
  const int actions[] = {0, 1, 2, 3, 2, 2, 0, 1, 3, 0};
  for (int a : actions) {
    quiet.step(0);
    busy.step(a);
    const auto dq = quiet.info().last_dispersion, db = busy.info().last_dispersion;
    EXPECT_EQ(dq, db);
    EXPECT_LE(std::abs(dq[0]), 1.0 / 30.0);
    EXPECT_LE(std::abs(dq[1]), 1.0 / 30.0);
  }
  EXPECT_NE(quiet.state(), busy.state());
}

// ---------------------------------------------------------------------------------------------
// Reward: shaping difference minus fuel, while flying free.

double fuel_of_step(LunarLander& env, const auto& action) {
  const double before = lunar_shaping(env.observation64());
  const StepResult r = env.step(action);
  EXPECT_FALSE(r.terminated);
  return lunar_shaping(env.observation64()) - before - r.reward;
}

TEST(LunarReward, DiscreteFuelCostIs03PerMainFrameAnd003PerSideFrame) {
  LunarLander env;
  env.reset(2);
  const std::pair<int, double> cases[] = {{0, 0.0}, {1, 0.03}, {2, 0.3}, {3, 0.03}, {0, 0.0}};
  for (const auto& [action, fuel] : cases) {
    EXPECT_NEAR(fuel_of_step(env, action), fuel, 1e-9) << action;
  }
}

TEST(LunarReward, ContinuousFuelCostScalesWithThrottle) {
  LunarLander env({.continuous = true});
  env.reset(2);
  struct Case {
    std::vector<double> action;
    double fuel;
  };
  const Case cases[] = {
      {{0.0, 0.0}, 0.0},                    // main engine off at 0, sides off inside (-0.5, 0.5)
      {{-0.7, 0.5}, 0.0},                   // main off below 0; |lateral| must exceed 0.5
      {{0.5, 0.0}, 0.3 * 0.75},             // m_power = (0.5 + 1)/2
      {{1.0, 0.0}, 0.3 * 1.0},              //
      {{3.0, 0.0}, 0.3 * 1.0},              // clipped to 1
      {{1e-3, 0.0}, 0.3 * (1e-3 + 1) / 2},  // any positive throttle runs it at 50% or more
      {{0.0, 0.75}, 0.03 * 0.75},           // right engine at 75%
      {{0.0, -0.6}, 0.03 * 0.6},            // left engine at 60%
      {{0.0, -5.0}, 0.03 * 1.0},            // clipped
      {{0.5, 1.0}, 0.3 * 0.75 + 0.03},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(fuel_of_step(env, c.action), c.fuel, 1e-7) << c.action[0] << ", " << c.action[1];
  }
}

TEST(LunarReward, TheFirstStepAfterResetIsAlreadyShaped) {
  // The reset step set prev_shaping, so the first step's reward is a shaping difference.
  LunarLander env;
  env.reset(9);
  const double before = lunar_shaping(env.observation64());
  const StepResult r = env.step(0);
  EXPECT_NEAR(r.reward, lunar_shaping(env.observation64()) - before, 1e-9);
  EXPECT_NE(r.reward, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Options.

TEST(LunarOptions, GravityMustLieStrictlyInsideMinus12To0) {
  for (double g : {-12.0, 0.0, -13.0, 1.0, std::nan("")}) {
    EXPECT_THROW(LunarLander({.gravity = g}), std::invalid_argument) << g;
  }
  EXPECT_THROW(LunarLander({.wind_power = INFINITY}), std::invalid_argument);
  EXPECT_THROW(LunarLander({.turbulence_power = std::nan("")}), std::invalid_argument);
  EXPECT_NO_THROW(LunarLander({.gravity = -11.99}));
}

TEST(LunarOptions, GravitySetsTheWorldsFreeFall) {
  LunarLander env({.gravity = -5.0});
  env.reset(4);
  EXPECT_DOUBLE_EQ(env.info().gravity, -5.0);
  for (int t = 0; t < 20; ++t) env.step(0);
  const double vy = env.state()[3];
  env.step(0);
  EXPECT_NEAR(env.state()[3] - vy, -5.0 * kDt, 1e-3);
}

double wind(long index, double power) {
  return std::tanh(std::sin(0.02 * index) + std::sin(std::numbers::pi * 0.01 * index)) * power;
}

TEST(LunarOptions, WindIndicesAreDrawnAtResetAndAdvanceWhileAirborne) {
  LunarLander env({.enable_wind = true});
  env.reset(8);
  const LunarLanderInfo first = env.info();
  // The reset step already used one index of each.
  EXPECT_GE(first.wind_index, -9999 + 1);
  EXPECT_LE(first.wind_index, 9999);
  EXPECT_GE(first.torque_index, -9999 + 1);
  EXPECT_LE(first.torque_index, 9999);
  env.step(0);
  EXPECT_EQ(env.info().wind_index, first.wind_index + 1);
  EXPECT_EQ(env.info().torque_index, first.torque_index + 1);
  env.reset(8);
  EXPECT_EQ(env.info().wind_index,
            first.wind_index);  // from the env's engine: same seed, same wind
  env.reset(9);
  EXPECT_NE(env.info().wind_index, first.wind_index);

  LunarLander calm;
  calm.reset(8);
  calm.step(0);
  EXPECT_EQ(calm.info().wind_index, 0);
}

TEST(LunarOptions, WindPushesTheSystemByItsForceTimesDt) {
  LunarLander env({.enable_wind = true, .wind_power = 15.0});
  env.reset(8);
  for (int t = 0; t < 20; ++t) env.step(0);
  for (int t = 0; t < 5; ++t) {
    const LunarLanderInfo before = env.info();
    env.step(0);
    const LunarLanderInfo after = env.info();
    const Momentum m0 = system_momentum(before, 0, 0), m1 = system_momentum(after, 0, 0);
    EXPECT_NEAR(m1.px - m0.px, wind(before.wind_index, 15.0) * kDt, 1e-4) << t;
  }
}

}  // namespace
}  // namespace fisherkit::envs
