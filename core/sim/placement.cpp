#include "core/sim/placement.h"

#include <cmath>

namespace rodcarry {

Part hit_test(const TaskConfig& task, const InitialCondition& ic, Vec2 p, double rod_pick) {
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  for (int i = 0; i < 2; ++i)
    if (std::hypot(p.x - c[size_t(i)].x, p.y - c[size_t(i)].y) <= task.robot_radius) return Part(i);
  // Distance to the segment between the robot centres.
  const double dx = c[0].x - c[1].x, dy = c[0].y - c[1].y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - c[1].x) * dx + (p.y - c[1].y) * dy) / len2 : 0;
  t = std::fmin(1.0, std::fmax(0.0, t));
  const double d = std::hypot(p.x - (c[1].x + t * dx), p.y - (c[1].y + t * dy));
  return d <= rod_pick ? Part::Rod : Part::None;
}

InitialCondition drag(const TaskConfig& task, const InitialCondition& ic, Part part, Vec2 from, Vec2 to) {
  InitialCondition out = ic;
  if (part == Part::Rod) {
    out.x += to.x - from.x;
    out.y += to.y - from.y;
    return out;
  }
  if (part != Part::Robot1 && part != Part::Robot2) return out;
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  const int moving = int(part), fixed = 1 - moving;
  // Where the grabbed robot would be, then back onto the circle about the other.
  const Vec2 target{c[size_t(moving)].x + to.x - from.x, c[size_t(moving)].y + to.y - from.y};
  const Vec2 pivot = c[size_t(fixed)];
  const double ang = std::atan2(target.y - pivot.y, target.x - pivot.x);
  // The rod's x axis points from robot 2 to robot 1.
  const double phi = moving == 0 ? ang : wrap_angle(ang + kPi);
  const double turn = wrap_angle(phi - ic.phi);
  const double L = task.rod_length;
  const Vec2 moved{pivot.x + L * std::cos(ang), pivot.y + L * std::sin(ang)};
  out.x = 0.5 * (pivot.x + moved.x);
  out.y = 0.5 * (pivot.y + moved.y);
  out.phi = phi;
  out.theta1 = wrap_angle(ic.theta1 + turn);
  out.theta2 = wrap_angle(ic.theta2 + turn);
  return out;
}

InitialCondition rotate(const InitialCondition& ic, Part part, double angle) {
  InitialCondition out = ic;
  switch (part) {
    case Part::Rod:
      out.phi = wrap_angle(ic.phi + angle);
      out.theta1 = wrap_angle(ic.theta1 + angle);
      out.theta2 = wrap_angle(ic.theta2 + angle);
      break;
    case Part::Robot1: out.theta1 = wrap_angle(ic.theta1 + angle); break;
    case Part::Robot2: out.theta2 = wrap_angle(ic.theta2 + angle); break;
    case Part::None: break;
  }
  return out;
}

std::optional<StartProblem> placement_problem(const TaskConfig& task, const InitialCondition& ic) {
  return check_start(task, ic);
}

}  // namespace rodcarry
