#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/geometry.h"

using namespace rodcarry;

TEST(Geometry, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  for (double a = -20; a < 20; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-9);
  }
}

TEST(Geometry, RodAxisPointsFromRobotTwoToRobotOne) {
  TaskConfig t;
  auto c = robot_centres(t, 1.0, -2.0, 0.0);
  EXPECT_DOUBLE_EQ(c[0].x, 2.0);  // robot 1 on the rod's +x side
  EXPECT_DOUBLE_EQ(c[1].x, 0.0);
  EXPECT_DOUBLE_EQ(c[0].y, -2.0);
  auto ic = perpendicular_start(0, 0, 0.3, -1);
  EXPECT_NEAR(ic.theta1, 0.3 - kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(ic.theta1, ic.theta2);
}

TEST(Geometry, WallsLeaveTheDoorwayOpen) {
  TaskConfig t;
  Wall w;
  // The middle of the doorway is 0.75 m from each jamb, minus the disc.
  EXPECT_NEAR(disc_clearance(t, {0.0, -5.5}, &w), 1.0 - 0.25, 1e-12);
  EXPECT_NEAR(disc_clearance(t, {4.0, 0.0}, &w), 1.0 - 0.25, 1e-12);
  EXPECT_EQ(w, Wall::East);
  EXPECT_LT(disc_clearance(t, {-1.1, -5.5}, &w), 0);
  EXPECT_EQ(w, Wall::SouthWest);
}

TEST(Geometry, CheckStartNamesTheRobotAndTheWall) {
  TaskConfig t;
  EXPECT_FALSE(check_start(t, perpendicular_start(0, 0, 0)));
  // Robot 1 (at x = 5.1) inside the east wall.
  auto p = check_start(t, perpendicular_start(4.1, 0, 0));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->part, 0);
  EXPECT_NE(p->message.find("robot 1"), std::string::npos) << p->message;
  EXPECT_NE(p->message.find("overlaps the east wall"), std::string::npos) << p->message;
  // Robot 2 too close (0.1 m) to the north wall: refused for clearance.
  p = check_start(t, perpendicular_start(0, 3.65, -kPi / 2));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->part, 1);
  EXPECT_NE(p->message.find("north wall"), std::string::npos) << p->message;
  EXPECT_NE(p->message.find("clearance"), std::string::npos) << p->message;
  // Robot 1 half in the doorway, robot 2 outside: not in the room.
  p = check_start(t, perpendicular_start(0, -6.0, kPi / 2));
  ASSERT_TRUE(p);
  EXPECT_NE(p->message.find("robot 1"), std::string::npos) << p->message;
  EXPECT_NE(p->message.find("not inside the room"), std::string::npos) << p->message;
  EXPECT_TRUE(check_start(t, {NAN, 0, 0, 0, 0}));
}
