#include "core/sim/shaping.h"

#include <algorithm>
#include <cmath>

namespace rodcarry {

double distance_to_go(const TaskConfig& t, double x, double y) {
  const double mouth_y = -t.room_half_size;
  const double out_y = -(t.room_half_size + t.wall_thickness) - t.robot_radius;
  const double half = std::max(0.0, 0.5 * t.door_width - t.robot_radius);
  if (y <= mouth_y) return std::max(0.0, y - out_y);
  const double cx = std::clamp(x, -half, half);  // nearest point of the mouth a disc fits through
  return std::hypot(x - cx, y - mouth_y) + (mouth_y - out_y);
}

double team_potential(const TaskConfig& t, double scale, const float* obs) {
  if (scale == 0) return 0;
  return -scale * (distance_to_go(t, obs[0], obs[1]) + distance_to_go(t, obs[12], obs[13]));
}

}  // namespace rodcarry
