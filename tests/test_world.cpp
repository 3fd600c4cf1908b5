#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/env.h"
#include "core/sim/rng.h"
#include "core/sim/world.h"
#include "tests/wall_drive.h"

using namespace rodcarry;

namespace {
double forward_speed(const BodyState& b) {
  return b.vx * std::cos(b.pose.theta) + b.vy * std::sin(b.pose.theta);
}
}  // namespace

TEST(World, ForwardActionSettlesAtCommandedSpeedAndTurnRate) {
  TaskConfig t;
  Env env(t);
  env.reset(perpendicular_start(0, 0, 0));
  for (int k = 0; k < 20; ++k) env.step({kForwardLeft, kForwardLeft});
  const WorldState s = env.state();
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(forward_speed(s.robots[i]), 1.5, 0.03);
    EXPECT_NEAR(s.robots[i].omega, kPi / 3, 0.03);
  }
}

TEST(World, BackwardActionSettlesAtMinusCommandedSpeed) {
  TaskConfig t;
  Env env(t);
  env.reset(perpendicular_start(0, 0, 0));
  for (int k = 0; k < 20; ++k) env.step({kBackwardRight, kBackwardRight});
  const WorldState s = env.state();
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(forward_speed(s.robots[i]), -1.5, 0.03);
    EXPECT_NEAR(s.robots[i].omega, -kPi / 3, 0.03);
  }
}

TEST(World, WheelsDoNotSlideSideways) {
  // Random play fights through the rod; the no-slip impulse (re-applied every
  // sub-step) keeps the sideways speed at the axle small next to the 1.5 m/s
  // drive. Measured after Box2D's joint solve, which is where any slip shows.
  TaskConfig t;
  Env env(t, false);
  Rng rng(5);
  double sum = 0;
  long n = 0, fast = 0;
  for (int ep = 0; ep < 20; ++ep) {
    env.reset(rng.next());
    for (int k = 0; k < 200 && !env.done(); ++k) {
      if (env.step({rng.below(4), rng.below(4)}).terminated) break;
      for (int i = 0; i < 2; ++i) {
        const double lat = std::abs(env.world().lateral_speed(i));
        sum += lat;
        fast += lat > 0.2;
        ++n;
      }
    }
  }
  EXPECT_GT(n, 2000);
  EXPECT_LT(sum / n, 0.045);          // under 3 % of the drive speed on average
  EXPECT_LT(double(fast) / n, 0.02);  // and rarely above 0.2 m/s (measured: 1.1 %)
  // A steady turn with both robots in step needs no slip at all.
  env.reset(perpendicular_start(0, 0, 0));
  for (int k = 0; k < 20; ++k) env.step({kForwardRight, kForwardRight});
  EXPECT_LT(std::abs(env.world().lateral_speed(0)), 0.02);
}

TEST(World, RodKeepsItsLengthThroughLongRandomRollouts) {
  TaskConfig t;
  Env env(t, false);
  Rng rng(11);
  double worst = 0;
  long steps = 0;
  for (int ep = 0; ep < 60; ++ep) {
    env.reset(rng.next());
    while (!env.done()) {
      env.step({rng.below(4), rng.below(4)});
      worst = std::max(worst, std::abs(env.world().rod_span() - t.rod_length));
      ++steps;
    }
  }
  EXPECT_GT(steps, 5000);
  EXPECT_LT(worst, 0.01);
}

TEST(World, ContactSaysWhichRobotTouchedWhichWall) {
  TaskConfig t;
  Env env(t);
  // Rod north-south near the east wall, both robots facing east.
  StepResult r = test_util::drive_forward_until_done(env, test_util::kFacingTheEastWall);
  ASSERT_EQ(r.info.outcome, Outcome::Wall);
  EXPECT_EQ(r.info.wall, Wall::East);
  EXPECT_TRUE(r.terminated);
  EXPECT_FLOAT_EQ(r.rewards[0], -100.0f);

  // Robot 2 into the west wall: rod east-west, robot 2 on the west end, both facing west.
  r = test_util::drive_forward_until_done(env, {-3.3, 2.0, 0.0, kPi, kPi});
  ASSERT_EQ(r.info.outcome, Outcome::Wall);
  EXPECT_EQ(r.info.wall_robot, 1);
  EXPECT_EQ(r.info.wall, Wall::West);
}

TEST(World, ContactPointsLieOnTheWallAndPushTheBodyOffIt) {
  // Both robots driven into the east wall (inner face x = 5): where it ends,
  // the contact points of the robot that touched lie on that face, within its
  // disc, the wall's push points west (into the robot), and it is a force.
  TaskConfig t;
  Env env(t);
  const StepResult r = test_util::drive_forward_until_done(env, test_util::kFacingTheEastWall);
  ASSERT_EQ(r.info.outcome, Outcome::Wall);
  const auto points = env.world().contact_points();
  ASSERT_FALSE(points.empty());
  const WorldState s = env.state();
  for (const ContactPoint& c : points) {
    ASSERT_TRUE(c.part == 0 || c.part == 1) << c.part;
    const BodyState& body = s.robots[size_t(c.part)];
    EXPECT_NEAR(c.point.x, t.room_half_size, 0.02);
    EXPECT_LE(std::hypot(c.point.x - body.pose.x, c.point.y - body.pose.y), t.robot_radius + 0.02);
    EXPECT_NEAR(c.normal.x, -1, 1e-3);
    EXPECT_NEAR(c.normal.y, 0, 1e-3);
    EXPECT_GE(c.force, 0);
  }
  // Nothing touches at a start in the open.
  env.reset({0, 0, 0, kPi / 2, kPi / 2});
  EXPECT_TRUE(env.world().contact_points().empty());
}

TEST(World, RodContactIsTrackedButIsNotARobotContact) {
  // The rod crosses the corner of the south wall west of the door; both robots
  // are clear of every wall (a pose only World accepts: robot 1 is outside).
  TaskConfig t;
  const double x2 = -0.5, y2 = -5.2, x1 = -1.8, y1 = -5.2 - std::sqrt(4.0 - 1.3 * 1.3);
  const double phi = std::atan2(y1 - y2, x1 - x2);
  World w(t, {0.5 * (x1 + x2), 0.5 * (y1 + y2), phi, 0, 0});
  w.substep({DriveCommand{}, DriveCommand{}});
  EXPECT_TRUE(w.contacts().rod_wall);
  EXPECT_FALSE(w.contacts().robot_wall[0]);
  EXPECT_FALSE(w.contacts().robot_wall[1]);
  // Its contact points are the rod's, on the wall's corner region.
  const auto points = w.contact_points();
  ASSERT_FALSE(points.empty());
  for (const ContactPoint& c : points) {
    EXPECT_EQ(c.part, 2);
    EXPECT_LT(c.point.y, -t.room_half_size + 0.05);
  }
}

TEST(World, AssemblyCannotPassTheDoorwayBroadside) {
  // Rod parallel to the south wall right above the door; both robots drive
  // south with heading feedback. The robots (2 m apart, 0.25 m discs) cannot
  // both fit in the 2 m doorway, so the assembly never gets out.
  TaskConfig t;
  Env env(t);
  env.reset({0, -3.5, 0, -kPi / 2, -kPi / 2});
  double lowest = 0;
  StepResult r;
  while (!env.done()) {
    const WorldState s = env.state();
    std::array<int, 2> a;
    for (int i = 0; i < 2; ++i)
      a[i] = wrap_angle(-kPi / 2 - s.robots[i].pose.theta) > 0 ? kForwardLeft : kForwardRight;
    r = env.step(a);
    lowest = std::min(lowest, env.state().rod.pose.y);
  }
  EXPECT_EQ(r.info.outcome, Outcome::Wall);
  EXPECT_TRUE(r.info.wall == Wall::SouthWest || r.info.wall == Wall::SouthEast);
  EXPECT_GT(lowest, -5.0);
}

TEST(World, RodAlongTheDoorwayGetsOut) {
  // The same drive with the rod perpendicular to the wall succeeds: the task
  // is about turning the rod, not about the doorway being too small.
  TaskConfig t;
  Env env(t);
  env.reset({0, -2.0, -kPi / 2, -kPi / 2, -kPi / 2});
  StepResult r;
  while (!env.done()) {
    const WorldState s = env.state();
    std::array<int, 2> a;
    for (int i = 0; i < 2; ++i) {
      // Head for x = 0, south.
      const double want = -kPi / 2 - 0.5 * s.robots[i].pose.x;
      a[i] = wrap_angle(want - s.robots[i].pose.theta) > 0 ? kForwardLeft : kForwardRight;
    }
    r = env.step(a);
  }
  EXPECT_EQ(r.info.outcome, Outcome::Success);
  EXPECT_FLOAT_EQ(r.rewards[0], 400.0f);
  EXPECT_LT(env.steps(), 120);
}
