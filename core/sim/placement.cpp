#include "core/sim/placement.h"

#include <cmath>

namespace rodcarry {

Part hit_test(const TaskConfig& task, const InitialCondition& ic, Vec2 p, double rod_pick) {
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  for (int i = 0; i < 2; ++i)
    if (std::hypot(p.x - c[size_t(i)].x, p.y - c[size_t(i)].y) <= task.robot_radius) return Part(i);
  // Distance to the segment between the robot centres, in the rod frame:
  // along the rod beyond its ends, and across it.
  const Eigen::Vector2d q = rod_frame(ic.x, ic.y, ic.phi).inverse() * Eigen::Vector2d(p.x, p.y);
  const double d = std::hypot(std::fmax(std::abs(q.x()) - 0.5 * task.rod_length, 0.0), q.y());
  return d <= rod_pick ? Part::Rod : Part::None;
}

InitialCondition drag(const TaskConfig& task, const InitialCondition& ic, Part part, Vec2 from,
                      Vec2 to) {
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
  const Eigen::Vector2d pivot(c[size_t(fixed)].x, c[size_t(fixed)].y);
  const Eigen::Vector2d target = Eigen::Vector2d(c[size_t(moving)].x, c[size_t(moving)].y) +
                                 Eigen::Vector2d(to.x - from.x, to.y - from.y);
  const Eigen::Vector2d toward = target - pivot;
  const double ang = std::atan2(toward.y(), toward.x());
  // The rod's x axis points from robot 2 to robot 1.
  const double phi = moving == 0 ? ang : wrap_angle(ang + kPi);
  const double turn = wrap_angle(phi - ic.phi);
  const Eigen::Vector2d centre =
      pivot + 0.5 * task.rod_length * Eigen::Vector2d(std::cos(ang), std::sin(ang));
  out.x = centre.x();
  out.y = centre.y();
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
    case Part::Robot1:
      out.theta1 = wrap_angle(ic.theta1 + angle);
      break;
    case Part::Robot2:
      out.theta2 = wrap_angle(ic.theta2 + angle);
      break;
    case Part::None:
      break;
  }
  return out;
}

std::optional<StartProblem> placement_problem(const TaskConfig& task, const InitialCondition& ic) {
  return check_start(task, ic);
}

}  // namespace rodcarry
