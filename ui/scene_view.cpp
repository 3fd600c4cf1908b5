#include "ui/scene_view.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace rodcarry::ui {

double floor_below(const TaskConfig& t) { return t.rod_length + 2 * t.robot_radius + 0.5; }

SceneTransform fit_scene(const TaskConfig& t, ImVec2 min, ImVec2 max) {
  const double outer = t.room_half_size + t.wall_thickness;
  const double below = floor_below(t);  // floor shown south of the doorway
  const double w = 2 * outer, h = 2 * outer + below;
  SceneTransform tf;
  tf.scale = float(std::min((max.x - min.x) / w, (max.y - min.y) / h));
  const float cx = 0.5f * (min.x + max.x);
  const float top = 0.5f * (min.y + max.y) - 0.5f * float(h) * tf.scale;
  tf.centre = ImVec2(cx, top + float(outer) * tf.scale);
  return tf;
}

WorldBox scene_extent(const TaskConfig& t) {
  const double o = t.room_half_size + t.wall_thickness;
  return {-o, -o - floor_below(t), o, o};
}

float follow_scale(const TaskConfig& t, float fit_scale, float robot_px) {
  return std::max(fit_scale, robot_px / float(2 * t.robot_radius));
}

namespace {
// One axis of follow_centre.
double follow_axis(double c, double lo, double hi, double half, double w0, double w1,
                   double margin) {
  if (2 * half >= w1 - w0) return 0.5 * (w0 + w1);
  const double m = std::clamp(half - 0.5 * (hi - lo), 0.0, margin);
  if (hi + m > c + half) c = hi + m - half;
  if (lo - m < c - half) c = lo - m + half;
  return std::clamp(c, w0 + half, w1 - half);
}
}  // namespace

Vec2 follow_centre(Vec2 centre, const WorldBox& box, double half_w, double half_h,
                   const WorldBox& world, double margin) {
  return {follow_axis(centre.x, box.x0, box.x1, half_w, world.x0, world.x1, margin),
          follow_axis(centre.y, box.y0, box.y1, half_h, world.y0, world.y1, margin)};
}

void draw_room(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t) {
  const double h = t.room_half_size, o = h + t.wall_thickness;
  dl->AddRectFilled(tf.to_screen(-o, o), tf.to_screen(o, -o - floor_below(t)), colors::kFloor);
  for (const auto& w : wall_rects(t))
    dl->AddRectFilled(tf.to_screen(w.x0, w.y1), tf.to_screen(w.x1, w.y0), colors::kWall);
  // The line a robot must cross to count as out.
  const double out_y = -o - t.robot_radius;
  dl->AddLine(tf.to_screen(-o, out_y), tf.to_screen(o, out_y),
              colors::with_alpha(colors::kWall, 90), 1.f);
}

void draw_robot(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t, const Pose2& p,
                ImU32 color, bool fill) {
  const ImVec2 c = tf.to_screen(p.x, p.y);
  const float r = float(t.robot_radius) * tf.scale;
  const double ct = std::cos(p.theta), st = std::sin(p.theta);
  // Wheels: two short bars on the axle, either side of the centre.
  const double half_b = 0.5 * t.wheel_separation + 0.02, wr = t.wheel_radius;
  for (int side : {-1, 1}) {
    const double wx = p.x - st * half_b * side, wy = p.y + ct * half_b * side;
    dl->AddLine(tf.to_screen(wx - ct * wr, wy - st * wr), tf.to_screen(wx + ct * wr, wy + st * wr),
                colors::kRod, std::max(2.f, 0.05f * tf.scale));
  }
  if (fill) dl->AddCircleFilled(c, r, color, 32);
  dl->AddCircle(c, r, fill ? colors::kRod : color, 32, 1.5f);
  const ImVec2 nose = tf.to_screen(p.x + ct * t.robot_radius, p.y + st * t.robot_radius);
  dl->AddLine(c, nose, fill ? IM_COL32(255, 255, 255, 255) : color, 2.f);
}

void draw_rod(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t, const Pose2& rod,
              ImU32 color, float thickness) {
  const double hx = 0.5 * t.rod_length * std::cos(rod.theta),
               hy = 0.5 * t.rod_length * std::sin(rod.theta);
  dl->AddLine(tf.to_screen(rod.x - hx, rod.y - hy), tf.to_screen(rod.x + hx, rod.y + hy), color,
              thickness);
}

namespace {
void draw_path(ImDrawList* dl, const SceneTransform& tf, const std::vector<Frame>& frames,
               int robot, ImU32 color, size_t from, size_t to = SIZE_MAX) {
  for (size_t k = std::max<size_t>(from, 1); k < std::min(to, frames.size()); ++k) {
    const Pose2& a = frames[k - 1].robots[size_t(robot)];
    const Pose2& b = frames[k].robots[size_t(robot)];
    dl->AddLine(tf.to_screen(a.x, a.y), tf.to_screen(b.x, b.y), color, 2.f);
  }
}
}  // namespace

void draw_episode(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t,
                  const std::vector<Frame>& frames, int rod_every) {
  if (frames.empty()) return;
  for (size_t k = 0; k < frames.size(); k += size_t(std::max(1, rod_every)))
    draw_rod(dl, tf, t, frames[k].rod, colors::with_alpha(colors::kRod, 70), 1.5f);
  draw_path(dl, tf, frames, 0, colors::with_alpha(colors::kRobot1, 200), 0);
  draw_path(dl, tf, frames, 1, colors::with_alpha(colors::kRobot2, 200), 0);
  const Frame& s = frames.front();
  draw_rod(dl, tf, t, s.rod, colors::with_alpha(colors::kRod, 160));
  draw_robot(dl, tf, t, s.robots[0], colors::with_alpha(colors::kRobot1, 110));
  draw_robot(dl, tf, t, s.robots[1], colors::with_alpha(colors::kRobot2, 110));
  const Frame& e = frames.back();
  draw_rod(dl, tf, t, e.rod, colors::kRod);
  draw_robot(dl, tf, t, e.robots[0], colors::kRobot1);
  draw_robot(dl, tf, t, e.robots[1], colors::kRobot2);
}

void draw_replay(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t,
                 const std::vector<Frame>& frames, int step, int rod_every) {
  if (frames.empty()) return;
  const size_t at = size_t(std::clamp(step, 0, int(frames.size()) - 1));
  for (size_t k = 0; k < frames.size(); k += size_t(std::max(1, rod_every)))
    draw_rod(dl, tf, t, frames[k].rod, colors::with_alpha(colors::kRod, k <= at ? 70 : 30), 1.5f);
  for (int r = 0; r < 2; ++r) {
    const ImU32 c = r == 0 ? colors::kRobot1 : colors::kRobot2;
    draw_path(dl, tf, frames, r, colors::with_alpha(c, 200), 0, at + 1);
    draw_path(dl, tf, frames, r, colors::with_alpha(c, 60), at + 1);
  }
  const Frame& s = frames.front();
  draw_rod(dl, tf, t, s.rod, colors::with_alpha(colors::kRod, 110));
  draw_robot(dl, tf, t, s.robots[0], colors::with_alpha(colors::kRobot1, 90));
  draw_robot(dl, tf, t, s.robots[1], colors::with_alpha(colors::kRobot2, 90));
  if (at + 1 < frames.size()) {  // the end, pale: the step on screen is the one in colour
    const Frame& e = frames.back();
    draw_rod(dl, tf, t, e.rod, colors::with_alpha(colors::kRod, 90));
    draw_robot(dl, tf, t, e.robots[0], colors::with_alpha(colors::kRobot1, 70), false);
    draw_robot(dl, tf, t, e.robots[1], colors::with_alpha(colors::kRobot2, 70), false);
  }
  const Frame& f = frames[at];
  draw_rod(dl, tf, t, f.rod, colors::kRod, 4.f);
  draw_robot(dl, tf, t, f.robots[0], colors::kRobot1);
  draw_robot(dl, tf, t, f.robots[1], colors::kRobot2);
}

void draw_contacts(ImDrawList* dl, const SceneTransform& tf,
                   const std::vector<EpisodeRecord::Touch>& contacts, int step) {
  constexpr ImU32 kContact = IM_COL32(215, 25, 35, 255);
  // In step order: the step's run of them.
  auto it = std::lower_bound(contacts.begin(), contacts.end(), step,
                             [](const EpisodeRecord::Touch& t, int k) { return t.step < k; });
  for (; it != contacts.end() && it->step == step; ++it) {
    const ContactPoint& c = it->contact;
    const ImVec2 p = tf.to_screen(c.point.x, c.point.y);
    const double len = std::min(1.5, 0.01 * c.force);
    if (c.force >= 1) {
      const ImVec2 q = tf.to_screen(c.point.x + c.normal.x * len, c.point.y + c.normal.y * len);
      dl->AddLine(p, q, kContact, 2.f);
      const float dx = q.x - p.x, dy = q.y - p.y, l = std::max(1.f, std::hypot(dx, dy));
      const float ux = dx / l, uy = dy / l, h = 6.f;
      dl->AddTriangleFilled(q, ImVec2(q.x - h * ux - 0.5f * h * uy, q.y - h * uy + 0.5f * h * ux),
                            ImVec2(q.x - h * ux + 0.5f * h * uy, q.y - h * uy - 0.5f * h * ux),
                            kContact);
      char label[24];
      std::snprintf(label, sizeof label, "%.0f N", c.force);
      dl->AddText(ImVec2(q.x + 4, q.y - 7), kContact, label);
    }
    dl->AddCircleFilled(p, 4.f, kContact);
  }
}

void draw_episode_ghost(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t,
                        const std::vector<Frame>& frames) {
  if (frames.empty()) return;
  // Dashed, in the robots' colours: the "original" of the Q plot's legend.
  for (size_t k = 0; k < frames.size(); k += 10)
    draw_rod(dl, tf, t, frames[k].rod, IM_COL32(60, 60, 60, 35), 1.5f);
  for (int r = 0; r < 2; ++r) {
    const ImU32 c = colors::with_alpha(r == 0 ? colors::kRobot1 : colors::kRobot2, 150);
    for (size_t k = 1; k < frames.size(); ++k) {
      if ((k / 3) % 2) continue;  // 3 steps drawn, 3 left out
      const Pose2& a = frames[k - 1].robots[size_t(r)];
      const Pose2& b = frames[k].robots[size_t(r)];
      dl->AddLine(tf.to_screen(a.x, a.y), tf.to_screen(b.x, b.y), c, 2.f);
    }
  }
}

void draw_pulled_steps(ImDrawList* dl, const SceneTransform& tf, const std::vector<Frame>& frames,
                       const std::vector<uint8_t>& perturbed) {
  const size_t n = std::min(perturbed.size(), frames.empty() ? 0 : frames.size() - 1);
  size_t k = 0;
  while (k < n) {
    if (!perturbed[k]) {
      ++k;
      continue;
    }
    const size_t from = k;
    while (k < n && perturbed[k]) ++k;
    for (size_t r = 0; r < 2; ++r) {
      std::vector<ImVec2> run;
      for (size_t i = from; i <= k; ++i)
        run.push_back(tf.to_screen(frames[i].robots[r].x, frames[i].robots[r].y));
      if (run.size() == 1) run.push_back(ImVec2(run[0].x + 1, run[0].y));
      dl->AddPolyline(run.data(), int(run.size()), colors::with_alpha(colors::kHand, 110), 0, 9.f);
    }
  }
}

void draw_live(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& t,
               const std::vector<Frame>& frames, size_t fade_frames) {
  if (frames.empty()) return;
  const size_t n = frames.size();
  const size_t from = n > fade_frames ? n - fade_frames : 0;
  for (size_t k = std::max<size_t>(from, 1); k < n; ++k) {
    const int alpha = int(40 + 200 * double(k - from) / double(std::max<size_t>(1, n - from)));
    for (int r = 0; r < 2; ++r) {
      const Pose2& a = frames[k - 1].robots[size_t(r)];
      const Pose2& b = frames[k].robots[size_t(r)];
      dl->AddLine(tf.to_screen(a.x, a.y), tf.to_screen(b.x, b.y),
                  colors::with_alpha(r == 0 ? colors::kRobot1 : colors::kRobot2, alpha), 2.f);
    }
  }
  const Frame& e = frames.back();
  draw_rod(dl, tf, t, e.rod, colors::kRod);
  draw_robot(dl, tf, t, e.robots[0], colors::kRobot1);
  draw_robot(dl, tf, t, e.robots[1], colors::kRobot2);
}

}  // namespace rodcarry::ui
