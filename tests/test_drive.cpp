#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/drive.h"
#include "core/sim/geometry.h"

using namespace rodcarry;

TEST(Drive, ActionsMapToTheSpecCommands) {
  TaskConfig t;
  EXPECT_DOUBLE_EQ(action_command(t, kForwardLeft).v, 1.5);
  EXPECT_NEAR(action_command(t, kForwardLeft).omega, kPi / 3, 1e-12);
  EXPECT_NEAR(action_command(t, kForwardRight).omega, -kPi / 3, 1e-12);
  EXPECT_DOUBLE_EQ(action_command(t, kBackwardLeft).v, -1.5);
  EXPECT_NEAR(action_command(t, kBackwardLeft).omega, kPi / 3, 1e-12);
  EXPECT_DOUBLE_EQ(action_command(t, kBackwardRight).v, -1.5);
  EXPECT_NEAR(action_command(t, kBackwardRight).omega, -kPi / 3, 1e-12);
}

TEST(Drive, WheelForceIsLimitedByTheWheelTorque) {
  TaskConfig t;
  const double limit = t.wheel_torque_limit / t.wheel_radius;  // 11.1 N
  const double dt = 0.005;
  // From rest to full speed: far more than one sub-step can give.
  DriveImpulse imp = drive_impulse(t, 0.1125, {0, 0, 0}, {1.5, 0}, dt);
  EXPECT_NEAR(imp.wheel_force[0], limit, 1e-9);
  EXPECT_NEAR(imp.wheel_force[1], limit, 1e-9);
  EXPECT_NEAR(imp.forward, 2 * limit * dt, 1e-12);
  // A small error is met exactly (no saturation, no overshoot).
  imp = drive_impulse(t, 0.1125, {1.49, 0, 0}, {1.5, 0}, dt);
  EXPECT_NEAR(imp.forward, t.robot_mass * 0.01, 1e-9);
  EXPECT_NEAR(imp.angular, 0, 1e-12);
  // Turning on the spot: opposite wheel forces.
  imp = drive_impulse(t, 0.1125, {0, 0, 0}, {0, kPi / 3}, dt);
  EXPECT_LT(imp.wheel_force[0], 0);
  EXPECT_GT(imp.wheel_force[1], 0);
}

TEST(Drive, SidewaysFrictionImpulseIsBounded) {
  TaskConfig t;
  const double dt = 0.005;
  DriveImpulse small = drive_impulse(t, 0.1125, {0, 0.01, 0}, {0, 0}, dt);
  EXPECT_NEAR(small.lateral, -t.robot_mass * 0.01, 1e-12);  // cancelled fully
  DriveImpulse big = drive_impulse(t, 0.1125, {0, 5.0, 0}, {0, 0}, dt);
  EXPECT_NEAR(big.lateral, -t.lateral_friction * t.robot_mass * 9.81 * dt, 1e-12);
}
