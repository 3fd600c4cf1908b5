#pragma once
// Plain geometry of the task (no Box2D here): poses, the walls as rectangles,
// initial conditions and their validity. The UI draws from these structs.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/config.h"

namespace rodcarry {

constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-π, π].
double wrap_angle(double a);

struct Vec2 {
  double x = 0, y = 0;
};

struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

enum class Wall { East, West, North, SouthWest, SouthEast };
// "east wall", ..., "south wall west of the door".
const char* wall_name(Wall w);

// An axis-aligned wall block, [x0, x1] × [y0, y1].
struct WallRect {
  Wall id;
  double x0, y0, x1, y1;
};
std::vector<WallRect> wall_rects(const TaskConfig& task);

// The start (docs/design.md §3): the rod centre, the rod angle φ (the rod's x axis points from
// robot 2 towards robot 1) and the two robot headings; all velocities start at zero.
struct InitialCondition {
  double x = 0, y = 0, phi = 0;
  double theta1 = 0, theta2 = 0;
  bool operator==(const InitialCondition& o) const {
    return x == o.x && y == o.y && phi == o.phi && theta1 == o.theta1 && theta2 == o.theta2;
  }
};

// Headings perpendicular to the rod, both facing the same side: `side` +1 turns
// them to φ + π/2, -1 to φ - π/2.
InitialCondition perpendicular_start(double x, double y, double phi, int side = 1);

// The rod frame of a rod pose: origin at the rod centre, x axis from robot 2
// towards robot 1 (angle φ). It maps rod coordinates to room coordinates:
// robot 1 sits at (L/2, 0), robot 2 at (-L/2, 0).
Eigen::Isometry2d rod_frame(double x, double y, double phi);

// Centres of robot 1 and robot 2 for a rod pose.
std::array<Vec2, 2> robot_centres(const TaskConfig& task, double x, double y, double phi);

// Why a start is not valid: which part overlaps (or is too close to) what.
struct StartProblem {
  int part;  // 0 = robot 1, 1 = robot 2, 2 = rod
  std::string message;
};

// Checks a start the way random starts are drawn: both robot discs inside the
// room with at least `task.start_clearance` to every wall. Empty when valid.
std::optional<StartProblem> check_start(const TaskConfig& task, const InitialCondition& ic);

// Signed clearance of a robot disc to the nearest wall of the room (negative
// when it overlaps one) and that wall.
double disc_clearance(const TaskConfig& task, Vec2 centre, Wall* nearest);

}  // namespace rodcarry
