#pragma once
// Taking the wheel (docs/app.md, "Take the wheel"): a person drives one
// robot with the keyboard or a gamepad while the policy drives the other.
// The directions the person holds become one of the robot's four actions
// (core/sim/drive.h) here, as a pure function of what is held.
#include <optional>

#include "core/sim/drive.h"

namespace rodcarry {

// The directions held: forward (↑ / W), backward (↓ / S), left (← / A), right (→ / D).
struct WheelInput {
  bool forward = false, backward = false, left = false, right = false;
  bool operator==(const WheelInput& o) const {
    return forward == o.forward && backward == o.backward && left == o.left && right == o.right;
  }
  bool operator!=(const WheelInput& o) const { return !(*this == o); }
};

// The action for the directions held at episode step `step`, after `last`
// (the action last driven by hand, -1 none); nullopt when nothing is held
// (opposite directions cancel). Forward or backward with left or right:
// that action. Forward or backward alone: left and right in turn, step by
// step, so that the robot goes straight on (every action turns). Left or
// right alone: in the direction last driven (forward at first).
inline std::optional<int> wheel_action(const WheelInput& in, int last, int step) {
  const int along = (in.forward ? 1 : 0) - (in.backward ? 1 : 0);  // +1 forward, -1 backward
  const int side = (in.left ? 1 : 0) - (in.right ? 1 : 0);         // +1 left, -1 right
  if (along == 0 && side == 0) return std::nullopt;
  const bool backward =
      along < 0 || (along == 0 && (last == kBackwardLeft || last == kBackwardRight));
  const bool left = side > 0 || (side == 0 && step % 2 == 0);
  return backward ? (left ? kBackwardLeft : kBackwardRight) : (left ? kForwardLeft : kForwardRight);
}

}  // namespace rodcarry
