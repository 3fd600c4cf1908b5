#pragma once
// The Box2D world of the task: the room's walls, two differential-drive robots
// and the rod on two free revolute joints at the robot centres. Box2D stays in
// world.cpp; callers see plain structs.
#include <array>
#include <memory>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/drive.h"
#include "core/sim/geometry.h"

class b2World;
class b2Body;
class b2MouseJoint;

namespace rodcarry {

struct BodyState {
  Pose2 pose;
  double vx = 0, vy = 0, omega = 0;  // world-frame linear velocity, turn rate
};

struct WorldState {
  std::array<BodyState, 2> robots;  // robot 1, robot 2
  BodyState rod;
};

// A hand pulling one body (docs/app.md, "Using it", the pull): a point of it, given in
// the body's own frame, is pulled towards a world target by a Box2D mouse
// joint whose force is bounded.
struct Push {
  int part = -1;          // 0 robot 1, 1 robot 2, 2 the rod
  Vec2 anchor;            // the grabbed point in the body's frame (m)
  Vec2 target;            // where the hand is, world frame (m)
  double max_force = 60;  // N: about 1.7 times a robot's weight
};

// What touched what since the last clear_contacts().
struct Contacts {
  std::array<bool, 2> robot_wall = {false, false};
  std::array<Wall, 2> wall = {Wall::East, Wall::East};  // valid where robot_wall is set
  bool rod_wall = false;
};

// A point where a body touches a wall now, and the wall's push on it.
struct ContactPoint {
  int part = -1;     // 0 robot 1, 1 robot 2, 2 the rod
  Vec2 point;        // world frame (m)
  Vec2 normal;       // unit, from the wall into the body
  double force = 0;  // N: the normal impulse of the last sub-step over its length
};

class World {
 public:
  // Builds the world for a start. The start is not validated here (Env does it).
  World(const TaskConfig& task, const InitialCondition& start);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // One physics sub-step: drive impulses for both robots, a Box2D step, then a
  // scan of touching contacts.
  void substep(const std::array<DriveCommand, 2>& commands);
  // Starts, moves or (nullptr) ends a push; it acts on every later sub-step.
  void set_push(const Push* push);
  // The body-frame point of `part` under world point p.
  Vec2 body_point(int part, Vec2 world) const;

  WorldState state() const;
  const Contacts& contacts() const { return contacts_; }
  // Every point where a robot or the rod touches a wall after the last sub-step.
  std::vector<ContactPoint> contact_points() const;
  void clear_contacts() { contacts_ = Contacts{}; }

  // Sideways velocity of a robot at its wheel axle (m/s), for tests.
  double lateral_speed(int robot) const;
  // Distance between the two robot centres (the rod's length as held by the joints).
  double rod_span() const;

  // The bare Box2D world, for the physics benchmark.
  b2World& box2d() { return *world_; }

 private:
  void scan_contacts();

  TaskConfig task_;
  double dt_;
  std::unique_ptr<b2World> world_;
  std::array<b2Body*, 2> robots_{};
  b2Body* rod_ = nullptr;
  b2Body* ground_ = nullptr;
  b2MouseJoint* push_joint_ = nullptr;
  Push push_;
  Contacts contacts_;
};

}  // namespace rodcarry
