// Taking the wheel: the directions held become an action (core/sim/wheel.h),
// from the keyboard or a gamepad's state (ui/wheel_input.h).
#include <gtest/gtest.h>

#include <map>

#include "ui/wheel_input.h"

using namespace rodcarry;
using namespace rodcarry::ui;

namespace {
WheelInput held(bool f, bool b, bool l, bool r) {
  WheelInput in;
  in.forward = f, in.backward = b, in.left = l, in.right = r;
  return in;
}
}  // namespace

TEST(Wheel, TwoDirectionsChooseThatAction) {
  for (int last : {-1, int(kForwardLeft), int(kBackwardRight)})
    for (int step : {0, 1}) {
      EXPECT_EQ(wheel_action(held(1, 0, 1, 0), last, step), kForwardLeft);
      EXPECT_EQ(wheel_action(held(1, 0, 0, 1), last, step), kForwardRight);
      EXPECT_EQ(wheel_action(held(0, 1, 1, 0), last, step), kBackwardLeft);
      EXPECT_EQ(wheel_action(held(0, 1, 0, 1), last, step), kBackwardRight);
    }
}

TEST(Wheel, NothingHeldOrOppositesCancelGiveNoAction) {
  EXPECT_FALSE(wheel_action(held(0, 0, 0, 0), kForwardLeft, 3));
  EXPECT_FALSE(wheel_action(held(1, 1, 0, 0), kForwardLeft, 3));
  EXPECT_FALSE(wheel_action(held(0, 0, 1, 1), -1, 0));
  EXPECT_FALSE(wheel_action(held(1, 1, 1, 1), -1, 0));
  // Forward and backward cancel, left stays: the last direction, to the left.
  EXPECT_EQ(wheel_action(held(1, 1, 1, 0), kBackwardRight, 0), kBackwardLeft);
}

TEST(Wheel, ForwardOrBackwardAloneGoesStraightOnByTurningEachWayInTurn) {
  int left = 0, right = 0;
  for (int step = 0; step < 10; ++step) {
    const auto a = wheel_action(held(1, 0, 0, 0), -1, step);
    ASSERT_TRUE(a);
    EXPECT_TRUE(*a == kForwardLeft || *a == kForwardRight);
    (*a == kForwardLeft ? left : right)++;
    EXPECT_NE(*a, *wheel_action(held(1, 0, 0, 0), -1, step + 1));  // the next step turns back
    const auto b = wheel_action(held(0, 1, 0, 0), kForwardLeft, step);
    EXPECT_TRUE(*b == kBackwardLeft || *b == kBackwardRight);
  }
  EXPECT_EQ(left, 5);
  EXPECT_EQ(right, 5);
}

TEST(Wheel, LeftOrRightAloneKeepsTheLastDirection) {
  EXPECT_EQ(wheel_action(held(0, 0, 1, 0), -1, 0), kForwardLeft);  // forward at first
  EXPECT_EQ(wheel_action(held(0, 0, 0, 1), -1, 1), kForwardRight);
  EXPECT_EQ(wheel_action(held(0, 0, 1, 0), kBackwardRight, 0), kBackwardLeft);
  EXPECT_EQ(wheel_action(held(0, 0, 0, 1), kBackwardLeft, 7), kBackwardRight);
  EXPECT_EQ(wheel_action(held(0, 0, 0, 1), kForwardLeft, 7), kForwardRight);
}

TEST(Wheel, ArrowsAndWasdAreTheSameDirections) {
  std::map<int, bool> down;
  auto keys = [&] { return keyboard_wheel([&](int k) { return down[k]; }); };
  EXPECT_EQ(keys(), held(0, 0, 0, 0));
  down[kKeyUp] = down[kKeyLeft] = true;
  EXPECT_EQ(keys(), held(1, 0, 1, 0));
  down.clear();
  down[kKeyW] = down[kKeyA] = true;
  EXPECT_EQ(keys(), held(1, 0, 1, 0));
  down.clear();
  down[kKeyS] = down[kKeyRight] = true;
  EXPECT_EQ(keys(), held(0, 1, 0, 1));
  down.clear();
  down[kKeyDown] = down[kKeyD] = true;
  EXPECT_EQ(keys(), held(0, 1, 0, 1));
}

TEST(Wheel, AGamepadsStickPastItsDeadZoneOrItsDpadAreDirections) {
  GamepadState g;
  EXPECT_EQ(gamepad_wheel(g), held(0, 0, 0, 0));
  g.axes[kPadLeftX] = 0.2f, g.axes[kPadLeftY] = -0.2f;  // a stick at rest drifts a little
  EXPECT_EQ(gamepad_wheel(g), held(0, 0, 0, 0));
  g.axes[kPadLeftY] = -0.9f;  // pushed up: forward (GLFW's y grows downwards)
  EXPECT_EQ(gamepad_wheel(g), held(1, 0, 0, 0));
  g.axes[kPadLeftX] = -0.7f;  // up and to the left
  EXPECT_EQ(gamepad_wheel(g), held(1, 0, 1, 0));
  EXPECT_EQ(wheel_action(gamepad_wheel(g), -1, 0), kForwardLeft);
  g.axes[kPadLeftX] = 0.6f, g.axes[kPadLeftY] = 0.8f;  // down and to the right
  EXPECT_EQ(wheel_action(gamepad_wheel(g), -1, 0), kBackwardRight);
  GamepadState d;  // the d-pad alone
  d.buttons[kPadDpadDown] = 1, d.buttons[kPadDpadLeft] = 1;
  EXPECT_EQ(gamepad_wheel(d), held(0, 1, 1, 0));
  d.buttons[kPadDpadDown] = 0, d.buttons[kPadDpadUp] = 1;
  d.buttons[kPadDpadLeft] = 0, d.buttons[kPadDpadRight] = 1;
  EXPECT_EQ(gamepad_wheel(d), held(1, 0, 0, 1));
  // The keyboard and the pad together: either one's directions.
  EXPECT_EQ(either(held(1, 0, 0, 0), held(0, 0, 0, 1)), held(1, 0, 0, 1));
}
