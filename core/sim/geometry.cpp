#include "core/sim/geometry.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rodcarry {

double wrap_angle(double a) {
  a = std::fmod(a, 2 * kPi);
  if (a <= -kPi) a += 2 * kPi;
  if (a > kPi) a -= 2 * kPi;
  return a;
}

const char* wall_name(Wall w) {
  switch (w) {
    case Wall::East:
      return "east wall";
    case Wall::West:
      return "west wall";
    case Wall::North:
      return "north wall";
    case Wall::SouthWest:
      return "south wall west of the door";
    case Wall::SouthEast:
      return "south wall east of the door";
  }
  return "wall";
}

std::vector<WallRect> wall_rects(const TaskConfig& t) {
  const double h = t.room_half_size, o = t.room_half_size + t.wall_thickness;
  const double d = t.door_width / 2;
  return {
      {Wall::East, h, -o, o, o},       {Wall::West, -o, -o, -h, o},
      {Wall::North, -h, h, h, o},      {Wall::SouthWest, -h, -o, -d, -h},
      {Wall::SouthEast, d, -o, h, -h},
  };
}

InitialCondition perpendicular_start(double x, double y, double phi, int side) {
  double th = wrap_angle(phi + (side >= 0 ? 1 : -1) * kPi / 2);
  return {x, y, wrap_angle(phi), th, th};
}

Eigen::Isometry2d rod_frame(double x, double y, double phi) {
  Eigen::Isometry2d f = Eigen::Isometry2d::Identity();
  f.translate(Eigen::Vector2d(x, y)).rotate(Eigen::Rotation2Dd(phi));
  return f;
}

std::array<Vec2, 2> robot_centres(const TaskConfig& t, double x, double y, double phi) {
  const Eigen::Isometry2d f = rod_frame(x, y, phi);
  const Eigen::Vector2d c1 = f * Eigen::Vector2d(0.5 * t.rod_length, 0),
                        c2 = f * Eigen::Vector2d(-0.5 * t.rod_length, 0);
  return {Vec2{c1.x(), c1.y()}, Vec2{c2.x(), c2.y()}};
}

double disc_clearance(const TaskConfig& t, Vec2 c, Wall* nearest) {
  // Distance from the disc edge to each wall rectangle; the room is convex apart
  // from the doorway, so the minimum over rectangles is exact.
  double best = 1e300;
  for (const auto& w : wall_rects(t)) {
    double dx = std::max({w.x0 - c.x, 0.0, c.x - w.x1});
    double dy = std::max({w.y0 - c.y, 0.0, c.y - w.y1});
    double dist;
    if (dx == 0 && dy == 0) {  // centre inside the block: negative depth
      dist = -std::min({c.x - w.x0, w.x1 - c.x, c.y - w.y0, w.y1 - c.y});
    } else {
      dist = std::hypot(dx, dy);
    }
    double gap = dist - t.robot_radius;
    if (gap < best) {
      best = gap;
      if (nearest) *nearest = w.id;
    }
  }
  return best;
}

std::optional<StartProblem> check_start(const TaskConfig& t, const InitialCondition& ic) {
  for (double v : {ic.x, ic.y, ic.phi, ic.theta1, ic.theta2})
    if (!std::isfinite(v))
      return StartProblem{2, "the start has a value that is not a finite number"};
  auto centres = robot_centres(t, ic.x, ic.y, ic.phi);
  const double h = t.room_half_size;
  for (int i = 0; i < 2; ++i) {
    const Vec2 c = centres[i];
    std::ostringstream os;
    os.precision(3);
    os << "robot " << i + 1 << " at (" << c.x << ", " << c.y << ") ";
    Wall w;
    const double gap = disc_clearance(t, c, &w);
    if (gap < 0) {
      os << "overlaps the " << wall_name(w);
      return StartProblem{i, os.str()};
    }
    // The disc must lie wholly inside the room (not in or past the doorway).
    if (std::abs(c.x) + t.robot_radius > h || std::abs(c.y) + t.robot_radius > h) {
      os << "is not inside the room";
      return StartProblem{i, os.str()};
    }
    if (gap < t.start_clearance) {
      os << "is " << gap << " m from the " << wall_name(w) << " (a start needs at least "
         << t.start_clearance << " m clearance to every wall)";
      return StartProblem{i, os.str()};
    }
  }
  return std::nullopt;
}

}  // namespace rodcarry
