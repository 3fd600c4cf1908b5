#include "core/sim/world.h"

#include <box2d/box2d.h>

#include <cmath>

namespace rodcarry {

namespace {

// Collision categories: robots and the rod collide with walls only (the rod
// holds the robots 2 m apart, so they never meet each other).
constexpr uint16 kWallBit = 0x1, kRobotBit = 0x2, kRodBit = 0x4;

// Fixture user data: what a fixture is. Walls store 16 + their Wall index.
constexpr uintptr_t kTagRobot1 = 1, kTagRobot2 = 2, kTagRod = 3, kTagWallBase = 16;

BodyState body_state(const b2Body* b) {
  BodyState s;
  const b2Vec2 p = b->GetPosition(), v = b->GetLinearVelocity();
  s.pose = {p.x, p.y, wrap_angle(b->GetAngle())};
  s.vx = v.x;
  s.vy = v.y;
  s.omega = b->GetAngularVelocity();
  return s;
}

}  // namespace

World::World(const TaskConfig& task, const InitialCondition& start)
    : task_(task), dt_(task.control_period / task.substeps) {
  world_ = std::make_unique<b2World>(b2Vec2(0, 0));  // top-down: no gravity in the plane
  world_->SetAllowSleeping(false);

  b2BodyDef wall_def;
  b2Body* walls = world_->CreateBody(&wall_def);
  ground_ = walls;
  for (const auto& w : wall_rects(task)) {
    b2PolygonShape box;
    const float hx = 0.5f * float(w.x1 - w.x0), hy = 0.5f * float(w.y1 - w.y0);
    box.SetAsBox(hx, hy, b2Vec2(float(0.5 * (w.x0 + w.x1)), float(0.5 * (w.y0 + w.y1))), 0);
    b2FixtureDef fd;
    fd.shape = &box;
    fd.friction = 0.3f;
    fd.filter.categoryBits = kWallBit;
    fd.filter.maskBits = kRobotBit | kRodBit;
    fd.userData.pointer = kTagWallBase + static_cast<uintptr_t>(w.id);
    walls->CreateFixture(&fd);
  }

  const auto centres = robot_centres(task, start.x, start.y, start.phi);
  const double thetas[2] = {start.theta1, start.theta2};
  for (int i = 0; i < 2; ++i) {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position.Set(float(centres[i].x), float(centres[i].y));
    bd.angle = float(thetas[i]);
    robots_[i] = world_->CreateBody(&bd);
    b2CircleShape disc;
    disc.m_radius = float(task.robot_radius);
    b2FixtureDef fd;
    fd.shape = &disc;
    fd.density = float(task.robot_mass / (kPi * task.robot_radius * task.robot_radius));
    fd.friction = 0.0f;  // sliding along a wall is not the drive's job; contact ends the episode
    fd.filter.categoryBits = kRobotBit;
    fd.filter.maskBits = kWallBit;
    fd.userData.pointer = i == 0 ? kTagRobot1 : kTagRobot2;
    robots_[i]->CreateFixture(&fd);
  }

  b2BodyDef rd;
  rd.type = b2_dynamicBody;
  rd.position.Set(float(start.x), float(start.y));
  rd.angle = float(start.phi);
  rod_ = world_->CreateBody(&rd);
  b2PolygonShape bar;
  // The bar spans centre to centre; Box2D's polygon skin adds b2_polygonRadius.
  const double half_w = std::max(task.rod_radius - b2_polygonRadius, 0.5 * b2_linearSlop);
  bar.SetAsBox(float(0.5 * task.rod_length), float(half_w));
  b2FixtureDef fd;
  fd.shape = &bar;
  fd.density = float(task.rod_mass / (task.rod_length * 2 * task.rod_radius));
  fd.friction = 0.3f;
  fd.filter.categoryBits = kRodBit;
  fd.filter.maskBits = kWallBit;
  fd.userData.pointer = kTagRod;
  rod_->CreateFixture(&fd);

  for (int i = 0; i < 2; ++i) {
    b2RevoluteJointDef jd;  // free: no motor, no limit
    jd.Initialize(rod_, robots_[i], robots_[i]->GetPosition());
    jd.collideConnected = false;
    world_->CreateJoint(&jd);
  }
}

World::~World() = default;

Vec2 World::body_point(int part, Vec2 w) const {
  const b2Body* b = part == 2 ? rod_ : robots_[size_t(part)];
  const b2Vec2 p = b->GetLocalPoint(b2Vec2(float(w.x), float(w.y)));
  return {p.x, p.y};
}

void World::set_push(const Push* push) {
  const bool same_grab = push_joint_ && push && push->part == push_.part &&
                         push->anchor.x == push_.anchor.x && push->anchor.y == push_.anchor.y &&
                         push->max_force == push_.max_force;
  if (push_joint_ && !same_grab) {
    world_->DestroyJoint(push_joint_);
    push_joint_ = nullptr;
  }
  if (!push || push->part < 0 || push->part > 2) return;
  push_ = *push;
  b2Body* body = push->part == 2 ? rod_ : robots_[size_t(push->part)];
  if (!push_joint_) {
    b2MouseJointDef def;
    def.bodyA = ground_;
    def.bodyB = body;
    def.target = body->GetWorldPoint(b2Vec2(float(push->anchor.x), float(push->anchor.y)));
    def.maxForce = float(push->max_force);
    b2LinearStiffness(def.stiffness, def.damping, 5.0f, 0.7f, def.bodyA, def.bodyB);
    push_joint_ = static_cast<b2MouseJoint*>(world_->CreateJoint(&def));
  }
  push_joint_->SetTarget(b2Vec2(float(push->target.x), float(push->target.y)));
}

void World::substep(const std::array<DriveCommand, 2>& commands) {
  for (int i = 0; i < 2; ++i) {
    b2Body* b = robots_[i];
    const float a = b->GetAngle();
    const b2Vec2 f(std::cos(a), std::sin(a)), n(-std::sin(a), std::cos(a));
    const b2Vec2 v = b->GetLinearVelocity();
    BodyVelocity bv{b2Dot(v, f), b2Dot(v, n), b->GetAngularVelocity()};
    const DriveImpulse imp = drive_impulse(task_, b->GetInertia(), bv, commands[i], dt_);
    b->ApplyLinearImpulseToCenter(float(imp.forward) * f + float(imp.lateral) * n, true);
    b->ApplyAngularImpulse(float(imp.angular), true);
  }
  world_->Step(float(dt_), task_.velocity_iterations, task_.position_iterations);
  scan_contacts();
}

void World::scan_contacts() {
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (!c->IsTouching()) continue;
    uintptr_t a = c->GetFixtureA()->GetUserData().pointer;
    uintptr_t b = c->GetFixtureB()->GetUserData().pointer;
    if (a >= kTagWallBase) std::swap(a, b);  // now b is the wall, if any
    if (b < kTagWallBase) continue;
    const Wall wall = static_cast<Wall>(b - kTagWallBase);
    if (a == kTagRod) {
      contacts_.rod_wall = true;
    } else if (a == kTagRobot1 || a == kTagRobot2) {
      const int i = a == kTagRobot1 ? 0 : 1;
      if (!contacts_.robot_wall[i]) {
        contacts_.robot_wall[i] = true;
        contacts_.wall[i] = wall;
      }
    }
  }
}

std::vector<ContactPoint> World::contact_points() const {
  std::vector<ContactPoint> out;
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (!c->IsTouching()) continue;
    uintptr_t a = c->GetFixtureA()->GetUserData().pointer;
    uintptr_t b = c->GetFixtureB()->GetUserData().pointer;
    // Box2D's normal points from fixture A to fixture B; ours from the wall into the body.
    float sign = -1.f;
    if (a >= kTagWallBase) std::swap(a, b), sign = 1.f;
    if (b < kTagWallBase || a < kTagRobot1 || a > kTagRod) continue;
    b2WorldManifold m;
    c->GetWorldManifold(&m);
    const b2Manifold* local = c->GetManifold();
    for (int i = 0; i < local->pointCount; ++i) {
      ContactPoint p;
      p.part = a == kTagRod ? 2 : int(a - kTagRobot1);
      p.point = {m.points[i].x, m.points[i].y};
      p.normal = {sign * m.normal.x, sign * m.normal.y};
      p.force = local->points[i].normalImpulse / dt_;
      out.push_back(p);
    }
  }
  return out;
}

WorldState World::state() const {
  WorldState s;
  for (int i = 0; i < 2; ++i) s.robots[i] = body_state(robots_[i]);
  s.rod = body_state(rod_);
  return s;
}

double World::lateral_speed(int robot) const {
  const b2Body* b = robots_[robot];
  const float a = b->GetAngle();
  return b2Dot(b->GetLinearVelocity(), b2Vec2(-std::sin(a), std::cos(a)));
}

double World::rod_span() const {
  return (robots_[0]->GetPosition() - robots_[1]->GetPosition()).Length();
}

}  // namespace rodcarry
