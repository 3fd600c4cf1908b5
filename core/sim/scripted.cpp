#include "core/sim/scripted.h"

#include <cmath>

#include "core/sim/drive.h"
#include "core/sim/geometry.h"

namespace rodcarry {

namespace {
// How far ahead of the leader the carrot sits on the line x = 0 (m).
constexpr double kCarrot = 2.5;
// Hysteresis for the forward / backward choice (rad beyond ±90°).
constexpr double kFlipMargin = 0.35;
}  // namespace

void ScriptedController::reset() {
  leader_ = -1;
  lined_up_ = false;
  reverse_ = {-1, -1};
}

int ScriptedController::steer(int robot, double heading, double desired) {
  const double err_fwd = wrap_angle(desired - heading);
  const double err_back = wrap_angle(desired - heading - kPi);
  int& rev = reverse_[robot];
  if (rev < 0)
    rev = std::abs(err_fwd) <= std::abs(err_back) ? 0 : 1;
  else if (rev == 0 && std::abs(err_fwd) > kPi / 2 + kFlipMargin)
    rev = 1;
  else if (rev == 1 && std::abs(err_back) > kPi / 2 + kFlipMargin)
    rev = 0;
  // Turning left (ω > 0) turns the body, and with it the back, anticlockwise.
  if (rev == 0) return err_fwd >= 0 ? kForwardLeft : kForwardRight;
  return err_back >= 0 ? kBackwardLeft : kBackwardRight;
}

std::array<int, 2> ScriptedController::act(const WorldState& s) {
  const double door_y = -task_.room_half_size;
  const double half_door = 0.5 * task_.door_width;
  auto to_go = [&](const Pose2& p) { return std::hypot(p.x, p.y - door_y); };
  if (leader_ < 0) leader_ = to_go(s.robots[0].pose) <= to_go(s.robots[1].pose) ? 0 : 1;
  const Pose2& L = s.robots[leader_].pose;
  const Pose2& F = s.robots[1 - leader_].pose;

  // The leader lines up on x = 0 high enough for the follower to fall in
  // behind it before the doorway; an assembly that starts too low and to the
  // side first heads north-and-inwards to get that room.
  const double room_needed = task_.rod_length * 1.75;
  const bool low = L.y < door_y + room_needed + std::abs(L.x);
  if (!lined_up_ && !low) lined_up_ = true;
  if (lined_up_ && std::abs(L.x) > half_door + 1.0 && L.y < door_y + 1.5) lined_up_ = false;
  double tx, ty;
  if (lined_up_) {
    tx = 0;
    ty = L.y - kCarrot;
  } else {
    tx = 0.3 * L.x;
    ty = L.y + kCarrot;
  }
  std::array<int, 2> a{};
  a[leader_] = steer(leader_, L.theta, std::atan2(ty - L.y, tx - L.x));
  a[1 - leader_] = steer(1 - leader_, F.theta, std::atan2(L.y - F.y, L.x - F.x));
  return a;
}

}  // namespace rodcarry
