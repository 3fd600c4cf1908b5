#include "core/sim/drive.h"

#include <algorithm>
#include <cmath>

namespace rodcarry {

namespace {
constexpr double kGravity = 9.81;
}

DriveCommand action_command(const TaskConfig& t, int action) {
  const double v =
      (action == kBackwardLeft || action == kBackwardRight) ? -t.linear_speed : t.linear_speed;
  const double w = (action == kForwardLeft || action == kBackwardLeft) ? t.turn_rate : -t.turn_rate;
  return {v, w};
}

DriveImpulse drive_impulse(const TaskConfig& t, double inertia, const BodyVelocity& vel,
                           const DriveCommand& cmd, double dt) {
  DriveImpulse out;
  const double m = t.robot_mass, half_b = 0.5 * t.wheel_separation;

  // No sideways slip: cancel the lateral velocity, as far as friction allows.
  const double max_lateral = t.lateral_friction * m * kGravity * dt;
  out.lateral = std::clamp(-m * vel.lateral, -max_lateral, max_lateral);

  // Wheel-speed tracking: the force pair that would reach the commanded wheel
  // speeds within this sub-step (for the robot alone), then each wheel's force
  // is limited by its torque. The rod's load makes the effective mass larger, so
  // this never overshoots; it converges over a few sub-steps.
  const double target_l = cmd.v - cmd.omega * half_b, target_r = cmd.v + cmd.omega * half_b;
  const double speed_l = vel.forward - vel.omega * half_b,
               speed_r = vel.forward + vel.omega * half_b;
  const double dv = 0.5 * ((target_l - speed_l) + (target_r - speed_r));
  const double dw = ((target_r - speed_r) - (target_l - speed_l)) / t.wheel_separation;
  const double force = m * dv / dt, torque = inertia * dw / dt;
  const double max_force = t.wheel_torque_limit / t.wheel_radius;
  double fl = 0.5 * force - torque / (2 * half_b);
  double fr = 0.5 * force + torque / (2 * half_b);
  fl = std::clamp(fl, -max_force, max_force);
  fr = std::clamp(fr, -max_force, max_force);
  out.wheel_force[0] = fl;
  out.wheel_force[1] = fr;
  out.forward = (fl + fr) * dt;
  out.angular = (fr - fl) * half_b * dt;
  return out;
}

}  // namespace rodcarry
