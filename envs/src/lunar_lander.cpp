// LunarLander on Box2D 2.4.1, following G:gym/envs/box2d/lunar_lander.py (gym 0.26.2) step by
// step. Geometry and engine arithmetic are done in double, as Python does, and handed to Box2D as
// float32; the observation is computed in double from Box2D's float32 values.

#include "fisherkit/envs/lunar_lander.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "env_checks.hpp"
#include "fisherkit/random/portable.hpp"

namespace fisherkit::envs {
namespace {

constexpr int kMaxEpisodeSteps = 1000;

constexpr double kScale = kLunarScale;
constexpr double kFps = kLunarFps;
constexpr double kW = kLunarWorldWidth;
constexpr double kH = kLunarWorldHeight;
constexpr double kMainEnginePower = 13.0;
constexpr double kSideEnginePower = 0.6;
constexpr double kInitialRandom = 1000.0;
constexpr double kLegAway = 20;
constexpr double kLegDown = 18;
constexpr double kLegW = 2, kLegH = 8;  // half extents, px
constexpr double kLegSpringTorque = 40;
constexpr double kSideEngineHeight = 14.0;
constexpr double kSideEngineAway = 12.0;
constexpr double kMainEngineYLocation = 4.0;
constexpr std::array<std::array<double, 2>, 6> kLanderPoly{
    {{-14, +17}, {-17, 0}, {-17, -10}, {+17, -10}, {+17, 0}, {+14, +17}}};
constexpr std::uint16_t kGroundCategory = 0x0001;
constexpr std::uint16_t kLanderCategory = 0x0010;
constexpr std::uint16_t kLegCategory = 0x0020;

b2Vec2 vec(double x, double y) {
  return b2Vec2(static_cast<float>(x), static_cast<float>(y));
}

LunarBodyState body_state(const b2Body& body) {
  LunarBodyState s;
  s.x = body.GetPosition().x;
  s.y = body.GetPosition().y;
  s.center_x = body.GetWorldCenter().x;
  s.center_y = body.GetWorldCenter().y;
  s.vx = body.GetLinearVelocity().x;
  s.vy = body.GetLinearVelocity().y;
  s.angle = body.GetAngle();
  s.angular_velocity = body.GetAngularVelocity();
  s.mass = body.GetMass();
  s.inertia =
      body.GetInertia() - body.GetMass() * b2Dot(body.GetLocalCenter(), body.GetLocalCenter());
  return s;
}

LunarJointInfo joint_info(const b2RevoluteJoint& joint) {
  LunarJointInfo j;
  j.local_anchor_a_x = joint.GetLocalAnchorA().x;
  j.local_anchor_a_y = joint.GetLocalAnchorA().y;
  j.local_anchor_b_x = joint.GetLocalAnchorB().x;
  j.local_anchor_b_y = joint.GetLocalAnchorB().y;
  j.reference_angle = joint.GetReferenceAngle();
  j.limit_enabled = joint.IsLimitEnabled();
  j.motor_enabled = joint.IsMotorEnabled();
  j.lower_angle = joint.GetLowerLimit();
  j.upper_angle = joint.GetUpperLimit();
  j.max_motor_torque = joint.GetMaxMotorTorque();
  j.motor_speed = joint.GetMotorSpeed();
  j.joint_angle = joint.GetJointAngle();
  return j;
}

}  // namespace

struct LunarLander::Impl final : b2ContactListener {
  LunarLanderOptions options;
  std::mt19937_64 engine{0};

  std::unique_ptr<b2World> world;
  b2Body* moon = nullptr;
  b2Body* lander = nullptr;
  std::array<b2Body*, 2> legs{};
  std::array<b2RevoluteJoint*, 2> joints{};

  LunarTerrain terrain;
  std::array<bool, 2> ground_contact{};
  bool game_over = false;
  std::optional<double> prev_shaping;
  std::array<double, 8> obs{};
  std::array<double, 2> last_dispersion{};
  long wind_idx = 0, torque_idx = 0;
  int world_steps = 0;
  int elapsed = 0;
  bool started = false;  // reset() has been called at least once
  bool running = false;  // the current episode has neither terminated nor been truncated

  explicit Impl(LunarLanderOptions o) : options(o) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() override { destroy_world(); }

  void destroy_world() {
    if (!world) return;
    world->SetContactListener(nullptr);
    world.reset();
    moon = lander = nullptr;
    legs = {};
    joints = {};
  }

  // numpy's uniform(low, high) and integers(low, high) (high excluded) as fisherkit::random's
  // portable mappings: the draws are reproducible whatever the standard library.
  double uniform(double low, double high) { return random::uniform(engine, low, high); }
  long integer(long low, long high) { return random::integer(engine, low, high); }

  void BeginContact(b2Contact* contact) override {
    const b2Body* a = contact->GetFixtureA()->GetBody();
    const b2Body* b = contact->GetFixtureB()->GetBody();
    // The lander's mask admits only the ground, so any contact of the hull is a crash.
    if (a == lander || b == lander) game_over = true;
    for (int i = 0; i < 2; ++i) {
      if (a == legs[i] || b == legs[i]) ground_contact[i] = true;
    }
  }
  // A flag, not a counter, as in Gym: a leg leaving one of two touching edges reads "no contact".
  void EndContact(b2Contact* contact) override {
    const b2Body* a = contact->GetFixtureA()->GetBody();
    const b2Body* b = contact->GetFixtureB()->GetBody();
    for (int i = 0; i < 2; ++i) {
      if (a == legs[i] || b == legs[i]) ground_contact[i] = false;
    }
  }

  void build_world() {
    destroy_world();
    world = std::make_unique<b2World>(vec(0, options.gravity));
    world->SetContactListener(this);
    game_over = false;
    prev_shaping.reset();
    ground_contact = {false, false};

    std::array<double, kLunarChunks + 1> height;
    for (double& h : height) h = uniform(0, kH / 2);
    terrain = lunar_terrain(height);

    b2BodyDef moon_def;  // static
    moon = world->CreateBody(&moon_def);
    {
      b2EdgeShape edge;
      edge.SetTwoSided(vec(0, 0), vec(kW, 0));
      b2FixtureDef fixture;  // Gym leaves this first edge at the defaults: friction 0.2
      fixture.shape = &edge;
      moon->CreateFixture(&fixture);
    }
    for (int i = 0; i < kLunarChunks - 1; ++i) {
      b2EdgeShape edge;
      edge.SetTwoSided(vec(terrain.chunk_x[i], terrain.smooth_y[i]),
                       vec(terrain.chunk_x[i + 1], terrain.smooth_y[i + 1]));
      b2FixtureDef fixture;
      fixture.shape = &edge;
      fixture.density = 0;
      fixture.friction = 0.1f;
      moon->CreateFixture(&fixture);
    }

    const double initial_y = kH;
    {
      b2BodyDef def;
      def.type = b2_dynamicBody;
      def.position = vec(kW / 2, initial_y);
      def.angle = 0.0f;
      lander = world->CreateBody(&def);
      std::array<b2Vec2, kLanderPoly.size()> vertices;
      for (std::size_t k = 0; k < kLanderPoly.size(); ++k) {
        vertices[k] = vec(kLanderPoly[k][0] / kScale, kLanderPoly[k][1] / kScale);
      }
      b2PolygonShape poly;
      poly.Set(vertices.data(), static_cast<int32>(vertices.size()));
      b2FixtureDef fixture;
      fixture.shape = &poly;
      fixture.density = 5.0f;
      fixture.friction = 0.1f;
      fixture.filter.categoryBits = kLanderCategory;
      fixture.filter.maskBits = kGroundCategory;
      fixture.restitution = 0.0f;
      lander->CreateFixture(&fixture);
      // A force, not an impulse: it acts during the next world step only.
      const double fx = uniform(-kInitialRandom, kInitialRandom);
      const double fy = uniform(-kInitialRandom, kInitialRandom);
      lander->ApplyForceToCenter(vec(fx, fy), true);
    }

    if (options.enable_wind) {
      wind_idx = integer(-9999, 9999);
      torque_idx = integer(-9999, 9999);
    }

    const int sides[2] = {-1, +1};
    for (int k = 0; k < 2; ++k) {
      const int i = sides[k];
      b2BodyDef def;
      def.type = b2_dynamicBody;
      def.position = vec(kW / 2 - i * kLegAway / kScale, initial_y);
      def.angle = static_cast<float>(i * 0.05);
      legs[k] = world->CreateBody(&def);
      b2PolygonShape box;
      box.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
      b2FixtureDef fixture;
      fixture.shape = &box;
      fixture.density = 1.0f;
      fixture.restitution = 0.0f;
      fixture.filter.categoryBits = kLegCategory;
      fixture.filter.maskBits = kGroundCategory;
      legs[k]->CreateFixture(&fixture);

      // As pybox2d sets them: no Initialize(), so the anchors do not coincide at creation (the
      // leg's is 0.6 m above the lander's origin) and the start angles ±0.05 lie outside the
      // limits; the joint pulls the leg into place during the first steps.
      b2RevoluteJointDef rjd;
      rjd.bodyA = lander;
      rjd.bodyB = legs[k];
      rjd.localAnchorA = vec(0, 0);
      rjd.localAnchorB = vec(i * kLegAway / kScale, kLegDown / kScale);
      rjd.enableMotor = true;
      rjd.enableLimit = true;
      rjd.maxMotorTorque = static_cast<float>(kLegSpringTorque);
      rjd.motorSpeed = static_cast<float>(+0.3 * i);
      if (i == -1) {
        rjd.lowerAngle = static_cast<float>(+0.9 - 0.5);
        rjd.upperAngle = static_cast<float>(+0.9);
      } else {
        rjd.lowerAngle = static_cast<float>(-0.9);
        rjd.upperAngle = static_cast<float>(-0.9 + 0.5);
      }
      joints[k] = static_cast<b2RevoluteJoint*>(world->CreateJoint(&rjd));
    }
    world_steps = 0;
  }

  // One Gym step with the engine powers already decoded: m_power 0 (off) or in [0.5, 1],
  // s_power 0 (off) or in [0.5, 1] with direction ±1. Returns the reward and termination.
  LunarOutcome advance(double m_power, double s_power, double direction) {
    if (options.enable_wind && !(ground_contact[0] || ground_contact[1])) {
      const double wind_mag =
          std::tanh(std::sin(0.02 * wind_idx) + std::sin(std::numbers::pi * 0.01 * wind_idx)) *
          options.wind_power;
      ++wind_idx;
      lander->ApplyForceToCenter(vec(wind_mag, 0.0), true);
      const double torque_mag =
          std::tanh(std::sin(0.02 * torque_idx) + std::sin(std::numbers::pi * 0.01 * torque_idx)) *
          options.turbulence_power;
      ++torque_idx;
      lander->ApplyTorque(static_cast<float>(torque_mag), true);
    }

    const double angle = lander->GetAngle();
    const double tip[2] = {std::sin(angle), std::cos(angle)};
    const double side[2] = {-tip[1], tip[0]};
    // Drawn on every step, whatever the action.
    const double d0 = uniform(-1.0, +1.0) / kScale;
    const double d1 = uniform(-1.0, +1.0) / kScale;
    last_dispersion = {d0, d1};

    if (m_power > 0) {
      const double ox = tip[0] * (kMainEngineYLocation / kScale + 2 * d0) + side[0] * d1;
      const double oy = -tip[1] * (kMainEngineYLocation / kScale + 2 * d0) - side[1] * d1;
      const double px = static_cast<double>(lander->GetPosition().x) + ox;
      const double py = static_cast<double>(lander->GetPosition().y) + oy;
      lander->ApplyLinearImpulse(
          vec(-ox * kMainEnginePower * m_power, -oy * kMainEnginePower * m_power), vec(px, py),
          true);
    }
    if (s_power > 0) {
      const double lever = 3 * d1 + direction * kSideEngineAway / kScale;
      const double ox = tip[0] * d0 + side[0] * lever;
      const double oy = -tip[1] * d0 - side[1] * lever;
      // 17 across but SIDE_ENGINE_HEIGHT = 14 up: Gym's inconsistent constants, kept, so the
      // thrust point (and the torque) depends on the orientation.
      const double px = static_cast<double>(lander->GetPosition().x) + ox - tip[0] * 17 / kScale;
      const double py =
          static_cast<double>(lander->GetPosition().y) + oy + tip[1] * kSideEngineHeight / kScale;
      lander->ApplyLinearImpulse(
          vec(-ox * kSideEnginePower * s_power, -oy * kSideEnginePower * s_power), vec(px, py),
          true);
    }

    world->Step(static_cast<float>(1.0 / kFps), 6 * 30, 2 * 30);
    ++world_steps;

    const b2Vec2 pos = lander->GetPosition();
    const b2Vec2 vel = lander->GetLinearVelocity();
    obs[0] = (static_cast<double>(pos.x) - kW / 2) / (kW / 2);
    obs[1] = (static_cast<double>(pos.y) - (terrain.helipad_y + kLegDown / kScale)) / (kH / 2);
    obs[2] = static_cast<double>(vel.x) * (kW / 2) / kFps;
    obs[3] = static_cast<double>(vel.y) * (kH / 2) / kFps;
    obs[4] = static_cast<double>(lander->GetAngle());
    obs[5] = 20.0 * static_cast<double>(lander->GetAngularVelocity()) / kFps;
    obs[6] = ground_contact[0] ? 1.0 : 0.0;
    obs[7] = ground_contact[1] ? 1.0 : 0.0;

    const double shaping = lunar_shaping(obs);
    double reward = prev_shaping ? shaping - *prev_shaping : 0.0;
    prev_shaping = shaping;
    reward -= m_power * 0.30;  // full main engine: -0.3 per frame
    reward -= s_power * 0.03;  // side engine: -0.03 per frame
    return lunar_outcome(reward, game_over, obs[0], lander->IsAwake());
  }

  std::vector<float> obs32() const { return {obs.begin(), obs.end()}; }

  [[noreturn]] void throw_not_running(const std::string& id) const {
    if (!started) {
      throw std::logic_error(id + ": step() called before reset(); call reset() first");
    }
    detail::throw_not_running(id, elapsed);
  }

  // Episode bookkeeping after advance(): Gym's TimeLimit truncates on the 1000th step.
  void finish(const LunarOutcome& outcome, StepResult& out) {
    ++elapsed;
    out.reward = outcome.reward;
    out.terminated = outcome.terminated;
    out.truncated = elapsed >= kMaxEpisodeSteps;
    running = !(out.terminated || out.truncated);
    out.obs.resize(obs.size());
    for (std::size_t i = 0; i < obs.size(); ++i) out.obs[i] = static_cast<float>(obs[i]);
  }
};

LunarLander::LunarLander(LunarLanderOptions options) {
  if (!(options.gravity > -12.0 && options.gravity < 0.0)) {
    throw std::invalid_argument(
        "LunarLanderOptions::gravity must lie strictly inside (-12, 0), got " +
        std::to_string(options.gravity));
  }
  if (!std::isfinite(options.wind_power)) {
    throw std::invalid_argument("LunarLanderOptions::wind_power must be finite");
  }
  if (!std::isfinite(options.turbulence_power)) {
    throw std::invalid_argument("LunarLanderOptions::turbulence_power must be finite");
  }
  impl_ = std::make_unique<Impl>(options);
}

LunarLander::~LunarLander() = default;
LunarLander::LunarLander(LunarLander&&) noexcept = default;
LunarLander& LunarLander::operator=(LunarLander&&) noexcept = default;

std::string LunarLander::id() const {
  return impl_->options.continuous ? "LunarLanderContinuous-v2" : "LunarLander-v2";
}

int LunarLander::num_actions() const {
  return impl_->options.continuous ? 0 : 4;
}

std::optional<BoxBounds> LunarLander::action_bounds() const {
  if (!impl_->options.continuous) return std::nullopt;
  return BoxBounds{{-1.0, -1.0}, {1.0, 1.0}};
}

std::vector<float> LunarLander::reset(std::optional<std::uint64_t> seed) {
  Impl& m = *impl_;
  if (seed) m.engine.seed(*seed);
  m.build_world();
  m.started = true;
  m.running = true;
  m.elapsed = 0;
  // Gym returns step(0)[0] (step([0, 0]) when continuous): one physics step, engines off, that
  // applies the initial push, consumes a dispersion draw and sets the shaping baseline. Its
  // reward and end flags are discarded.
  m.advance(0.0, 0.0, 0.0);
  return m.obs32();
}

void LunarLander::step_into(int action, StepResult& out) {
  Impl& m = *impl_;
  if (m.options.continuous) {
    throw std::logic_error(id() +
                           ": has continuous actions (main, lateral); call step(vector<double>), "
                           "not step(int)");
  }
  if (action < 0 || action > 3) detail::throw_invalid_action(id(), action, 4);
  if (!m.running) m.throw_not_running(id());
  const double m_power = action == 2 ? 1.0 : 0.0;
  const double s_power = (action == 1 || action == 3) ? 1.0 : 0.0;
  const double direction = action - 2;  // 1 -> -1 (left engine), 3 -> +1 (right engine)
  m.finish(m.advance(m_power, s_power, direction), out);
}

void LunarLander::step_into(const std::vector<double>& action, StepResult& out) {
  Impl& m = *impl_;
  if (!m.options.continuous) detail::throw_continuous_on_discrete(id());
  if (action.size() != 2) {
    throw std::invalid_argument(id() + ": the action has " + std::to_string(action.size()) +
                                " components, expected 2 (main, lateral)");
  }
  if (!std::isfinite(action[0]) || !std::isfinite(action[1])) {
    throw std::invalid_argument(id() + ": the action contains a non-finite value");
  }
  if (!m.running) m.throw_not_running(id());
  // gym 0.26: np.clip(action, -1, +1).astype(np.float32).
  const double main = static_cast<float>(std::clamp(action[0], -1.0, 1.0));
  const double lateral = static_cast<float>(std::clamp(action[1], -1.0, 1.0));
  double m_power = 0.0;
  if (main > 0.0) m_power = (std::clamp(main, 0.0, 1.0) + 1.0) * 0.5;  // 0.5 .. 1
  double s_power = 0.0, direction = 0.0;
  if (std::abs(lateral) > 0.5) {
    direction = lateral > 0 ? 1.0 : -1.0;
    s_power = std::clamp(std::abs(lateral), 0.5, 1.0);
  }
  m.finish(m.advance(m_power, s_power, direction), out);
}

StepResult LunarLander::step(int action) {
  StepResult out;
  step_into(action, out);
  return out;
}

StepResult LunarLander::step(const std::vector<double>& action) {
  StepResult out;
  step_into(action, out);
  return out;
}

std::vector<double> LunarLander::observation64() const {
  if (!impl_->started) throw std::logic_error("LunarLander::observation64: call reset() first");
  return {impl_->obs.begin(), impl_->obs.end()};
}

std::vector<double> LunarLander::state() const {
  if (!impl_->started) throw std::logic_error("LunarLander::state: call reset() first");
  const b2Body& l = *impl_->lander;
  return {l.GetPosition().x,       l.GetPosition().y, l.GetLinearVelocity().x,
          l.GetLinearVelocity().y, l.GetAngle(),      l.GetAngularVelocity()};
}

void LunarLander::set_state(const std::vector<double>&) {
  throw std::logic_error(
      "LunarLander::set_state: not supported (a Box2D world with terrain, legs and contacts "
      "cannot be set from a state vector)");
}

int LunarLander::elapsed_steps() const {
  return impl_->elapsed;
}

const LunarLanderOptions& LunarLander::options() const {
  return impl_->options;
}

bool LunarLander::running() const {
  return impl_->running;
}

LunarLanderInfo LunarLander::info() const {
  const Impl& m = *impl_;
  if (!m.started) throw std::logic_error("LunarLander::info: call reset() first");
  LunarLanderInfo info;
  info.terrain = m.terrain;
  // Box2D prepends fixtures; list them in creation order.
  for (const b2Fixture* f = m.moon->GetFixtureList(); f; f = f->GetNext()) {
    const auto* edge = static_cast<const b2EdgeShape*>(f->GetShape());
    LunarEdgeInfo e;
    e.x1 = edge->m_vertex1.x;
    e.y1 = edge->m_vertex1.y;
    e.x2 = edge->m_vertex2.x;
    e.y2 = edge->m_vertex2.y;
    e.friction = f->GetFriction();
    e.two_sided = !edge->m_oneSided;
    e.category_bits = f->GetFilterData().categoryBits;
    e.mask_bits = f->GetFilterData().maskBits;
    info.ground.insert(info.ground.begin(), e);
  }
  info.lander = body_state(*m.lander);
  const b2Fixture& hull = *m.lander->GetFixtureList();
  info.lander_category_bits = hull.GetFilterData().categoryBits;
  info.lander_mask_bits = hull.GetFilterData().maskBits;
  info.lander_friction = hull.GetFriction();
  info.lander_restitution = hull.GetRestitution();
  info.lander_density = hull.GetDensity();
  for (int k = 0; k < 2; ++k) {
    info.legs[k] = body_state(*m.legs[k]);
    info.joints[k] = joint_info(*m.joints[k]);
    const b2Fixture& leg = *m.legs[k]->GetFixtureList();
    info.leg_category_bits[k] = leg.GetFilterData().categoryBits;
    info.leg_mask_bits[k] = leg.GetFilterData().maskBits;
    info.leg_friction[k] = leg.GetFriction();
    info.leg_restitution[k] = leg.GetRestitution();
    info.leg_density[k] = leg.GetDensity();
  }
  info.ground_contact = m.ground_contact;
  info.game_over = m.game_over;
  info.awake = m.lander->IsAwake();
  info.last_dispersion = m.last_dispersion;
  info.world_steps = m.world_steps;
  info.gravity = m.world->GetGravity().y;
  info.wind_index = m.wind_idx;
  info.torque_index = m.torque_idx;
  return info;
}

}  // namespace fisherkit::envs
