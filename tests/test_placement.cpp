// Placement by hand (core/placement): hit testing, dragging, rotating and the
// validity message, on the real task geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/placement.h"

using namespace rodcarry;

namespace {
TaskConfig task;

double span(const InitialCondition& ic) {
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  return std::hypot(c[0].x - c[1].x, c[0].y - c[1].y);
}
}  // namespace

TEST(Placement, HitTestFindsRobotsRodAndNothing) {
  const InitialCondition ic =
      perpendicular_start(0, 1, 0);  // robot 1 at (1, 1), robot 2 at (-1, 1)
  EXPECT_EQ(hit_test(task, ic, {1.1, 1.0}), Part::Robot1);
  EXPECT_EQ(hit_test(task, ic, {-0.9, 0.9}), Part::Robot2);
  EXPECT_EQ(hit_test(task, ic, {0.2, 1.05}), Part::Rod);
  EXPECT_EQ(hit_test(task, ic, {0.2, 1.5}), Part::None);
  EXPECT_EQ(hit_test(task, ic, {3, 3}), Part::None);
}

TEST(Placement, DraggingTheRodTranslatesEverything) {
  const InitialCondition ic = perpendicular_start(0, 1, 0.3);
  const InitialCondition out = drag(task, ic, Part::Rod, {0.1, 1.0}, {1.1, -0.5});
  EXPECT_NEAR(out.x, 1.0, 1e-12);
  EXPECT_NEAR(out.y, -0.5, 1e-12);
  EXPECT_DOUBLE_EQ(out.phi, ic.phi);
  EXPECT_DOUBLE_EQ(out.theta1, ic.theta1);
}

TEST(Placement, DraggingARobotSwingsTheRodAboutTheOther) {
  const InitialCondition ic = perpendicular_start(0, 0, 0);  // robot 1 (1, 0), robot 2 (-1, 0)
  // Pull robot 1 straight up by 2 m: it ends on the circle about robot 2.
  const InitialCondition out = drag(task, ic, Part::Robot1, {1, 0}, {1, 2});
  const auto c = robot_centres(task, out.x, out.y, out.phi);
  EXPECT_NEAR(c[1].x, -1, 1e-9);  // robot 2 stays put
  EXPECT_NEAR(c[1].y, 0, 1e-9);
  EXPECT_NEAR(span(out), task.rod_length, 1e-9);
  EXPECT_NEAR(out.phi, std::atan2(2.0, 2.0), 1e-9);
  // The headings turned with the rod (still perpendicular to it).
  EXPECT_NEAR(wrap_angle(out.theta1 - out.phi), kPi / 2, 1e-9);
  EXPECT_NEAR(wrap_angle(out.theta2 - out.phi), kPi / 2, 1e-9);
  // Dragging robot 2 keeps robot 1 fixed.
  const InitialCondition out2 = drag(task, ic, Part::Robot2, {-1, 0}, {-1, -2});
  const auto c2 = robot_centres(task, out2.x, out2.y, out2.phi);
  EXPECT_NEAR(c2[0].x, 1, 1e-9);
  EXPECT_NEAR(c2[0].y, 0, 1e-9);
  EXPECT_NEAR(span(out2), task.rod_length, 1e-9);
}

TEST(Placement, RotateTurnsTheRodOrOneHeading) {
  const InitialCondition ic = perpendicular_start(0, 0, 0);
  const InitialCondition rod = rotate(ic, Part::Rod, 0.5);
  EXPECT_NEAR(rod.phi, 0.5, 1e-12);
  EXPECT_NEAR(rod.theta1, ic.theta1 + 0.5, 1e-12);
  EXPECT_NEAR(rod.theta2, ic.theta2 + 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(rod.x, ic.x);
  const InitialCondition r2 = rotate(ic, Part::Robot2, -kPi);
  EXPECT_DOUBLE_EQ(r2.phi, ic.phi);
  EXPECT_DOUBLE_EQ(r2.theta1, ic.theta1);
  EXPECT_NEAR(std::abs(wrap_angle(r2.theta2 - ic.theta2)), kPi, 1e-12);
}

TEST(Placement, ValidityNamesThePartAndTheWall) {
  EXPECT_FALSE(placement_problem(task, perpendicular_start(0, 1, 0)).has_value());
  // Dragged so that robot 1 sits in the east wall.
  InitialCondition ic = drag(task, perpendicular_start(0, 1, 0), Part::Rod, {0, 1}, {4.0, 1});
  auto p = placement_problem(task, ic);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->part, 0);
  EXPECT_NE(p->message.find("robot 1"), std::string::npos) << p->message;
  EXPECT_NE(p->message.find("east wall"), std::string::npos) << p->message;
  // Robot 2 too close to the west wall (inside the room, under the clearance).
  ic = perpendicular_start(-3.6, 0, 0);  // robot 2 at x = -4.6: 0.15 m from the wall
  p = placement_problem(task, ic);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->part, 1);
  EXPECT_NE(p->message.find("clearance"), std::string::npos) << p->message;
}
