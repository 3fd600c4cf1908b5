// Taking the wheel from the keyboard or a gamepad (docs/app.md, "Take the
// wheel"): what is held, as the directions of core/sim/wheel.h. Pure
// functions of the key and gamepad state, so that they are tested without a
// window or a gamepad (tests/test_key_taps.cpp).
#pragma once

#include <array>

#include "core/sim/wheel.h"

namespace rodcarry::ui {

// GLFW's key codes (ImGui's GLFW backend indexes io.KeysDown by them; the
// off-screen renderer uses the same; window.cpp checks them).
constexpr int kKeyRight = 262, kKeyLeft = 263, kKeyDown = 264, kKeyUp = 265;
constexpr int kKeyW = 'W', kKeyA = 'A', kKeyS = 'S', kKeyD = 'D';

// The directions held on the keyboard: `down(key)` is whether a key is down.
template <class Down>
WheelInput keyboard_wheel(Down&& down) {
  WheelInput in;
  in.forward = down(kKeyUp) || down(kKeyW);
  in.backward = down(kKeyDown) || down(kKeyS);
  in.left = down(kKeyLeft) || down(kKeyA);
  in.right = down(kKeyRight) || down(kKeyD);
  return in;
}

// A gamepad's state as GLFW 3.3 gives it (GLFWgamepadstate): 6 axes in
// [-1, 1] and 15 buttons (1 pressed), in GLFW's standard layout.
struct GamepadState {
  std::array<float, 6> axes{};
  std::array<unsigned char, 15> buttons{};
};
constexpr int kPadLeftX = 0, kPadLeftY = 1;  // GLFW_GAMEPAD_AXIS_LEFT_X / _Y (y down is +)
constexpr int kPadDpadUp = 11, kPadDpadRight = 12, kPadDpadDown = 13, kPadDpadLeft = 14;
// How far the stick must lean to count as a direction (a resting stick reads
// up to about ±0.1).
constexpr float kPadDeadZone = 0.35f;

// The directions held on a gamepad: the left stick leaning past the dead
// zone, or the d-pad.
inline WheelInput gamepad_wheel(const GamepadState& g) {
  WheelInput in;
  const float x = g.axes[kPadLeftX], y = g.axes[kPadLeftY];
  in.forward = y < -kPadDeadZone || g.buttons[kPadDpadUp];
  in.backward = y > kPadDeadZone || g.buttons[kPadDpadDown];
  in.left = x < -kPadDeadZone || g.buttons[kPadDpadLeft];
  in.right = x > kPadDeadZone || g.buttons[kPadDpadRight];
  return in;
}

// Either source: a direction held on the keyboard or on the gamepad.
inline WheelInput either(const WheelInput& a, const WheelInput& b) {
  return {a.forward || b.forward, a.backward || b.backward, a.left || b.left, a.right || b.right};
}

}  // namespace rodcarry::ui
