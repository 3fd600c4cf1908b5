#pragma once
// The task's mirror symmetry about x = 0 (train.mirror, docs/learning.md):
// the room, the doorway (centred at x = 0), the rewards and the drive are
// symmetric, so the mirror image of a transition is a transition. A body's
// (x, y, θ, ẋ, ẏ, θ̇) becomes (−x, y, π − θ, −ẋ, ẏ, −θ̇); a left turn becomes a
// right one (forward-left ↔ forward-right, backward-left ↔ backward-right).
#include <cmath>

#include "core/sim/drive.h"
#include "core/sim/env.h"

namespace rodcarry {

// An observation (kObsSize floats: self, rod, teammate) mirrored into `out`.
inline void mirror_observation(const float* in, float* out) {
  for (int b = 0; b < kObsSize; b += 6) {
    out[b + 0] = -in[b + 0];
    out[b + 1] = in[b + 1];
    // π − θ, wrapped to (−π, π] as observations are
    float t = float(M_PI) - in[b + 2];
    if (t > float(M_PI)) t -= float(2 * M_PI);
    out[b + 2] = t;
    out[b + 3] = -in[b + 3];
    out[b + 4] = in[b + 4];
    out[b + 5] = -in[b + 5];
  }
}

// A robot's action (0..3, drive.h's order) mirrored: left and right swapped.
constexpr int mirror_action(int action) { return action ^ 1; }
// A centralized joint action 4·a1 + a2 mirrored: each robot's turn swapped.
constexpr int mirror_joint_action(int joint) { return joint ^ 5; }

static_assert(mirror_action(kForwardLeft) == kForwardRight &&
                  mirror_action(kBackwardRight) == kBackwardLeft,
              "drive.h's action order");
static_assert(mirror_joint_action(4 * kForwardLeft + kBackwardLeft) ==
                  4 * kForwardRight + kBackwardRight,
              "joint action = 4·a1 + a2");

}  // namespace rodcarry
