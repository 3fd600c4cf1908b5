#pragma once
// The differential-drive model (docs/design.md §1), independent of Box2D: a commanded
// (v, ω) becomes two wheel speeds; each wheel tracks its speed with a force that
// the wheel torque limit bounds; a bounded friction impulse cancels sideways
// velocity. World applies the result on every physics sub-step.
#include "core/sim/config.h"

namespace rodcarry {

struct DriveCommand {
  double v = 0;      // forward speed (m/s)
  double omega = 0;  // turn rate (rad/s)
};

// The four actions of each robot (docs/design.md §2), in index order.
enum Action { kForwardLeft = 0, kForwardRight = 1, kBackwardLeft = 2, kBackwardRight = 3 };
constexpr int kActions = 4;
constexpr int kJointActions = kActions * kActions;  // centralized: index = 4·a1 + a2
DriveCommand action_command(const TaskConfig& task, int action);

// Velocity of a robot in its body frame.
struct BodyVelocity {
  double forward = 0, lateral = 0, omega = 0;
};

// Impulses for one sub-step of length dt, in the body frame.
struct DriveImpulse {
  double forward = 0;              // N·s along the heading
  double lateral = 0;              // N·s sideways (friction, bounded by μ m g dt)
  double angular = 0;              // N·m·s about the centre
  double wheel_force[2] = {0, 0};  // left, right (N), after the torque limit
};

// `inertia` is the robot's rotational inertia about its centre.
DriveImpulse drive_impulse(const TaskConfig& task, double inertia, const BodyVelocity& vel,
                           const DriveCommand& cmd, double dt);

}  // namespace rodcarry
