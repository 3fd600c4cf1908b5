// The app end to end, off-screen: synthetic mouse events fed to ImGui drag and
// rotate the robots in placement mode, and the pixels show the result.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/presets.h"
#include "core/learn/session.h"
#include "ui/app.h"
#include "ui/offscreen.h"

using namespace rodcarry;

namespace {
struct Harness {
  Config config;
  Session session{config, SessionOptions{}};
  ui::OffscreenRenderer renderer{1280, 800};
  std::unique_ptr<ui::App> app;
  Harness() {
    session.load_model(std::string(RODCARRY_SOURCE_DIR) + "/assets/models/homogeneous");
    app = std::make_unique<ui::App>(session, config, ui::AppOptions{});
  }
  // One frame with the mouse at world point p (button down or not).
  const std::vector<uint8_t>& frame_at(Vec2 p, bool down, float wheel = 0) {
    ImGuiIO& io = renderer.io();
    const ImVec2 s = app->scene_transform().to_screen(p.x, p.y);
    io.MousePos = s;
    io.MouseDown[0] = down;
    io.MouseWheel = wheel;
    return renderer.render([&] { app->frame(); });
  }
  ImVec2 screen(Vec2 p) const { return app->scene_transform().to_screen(p.x, p.y); }
};
ImU32 pixel(const std::vector<uint8_t>& img, ImVec2 p) {
  const size_t i = (size_t(int(p.y)) * 1280 + size_t(int(p.x))) * 4;
  return IM_COL32(img[i], img[i + 1], img[i + 2], 255);
}
int channel(ImU32 c, int k) { return int((c >> (8 * k)) & 0xFF); }
bool near_colour(ImU32 a, ImU32 b, int tol) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(channel(a, k) - channel(b, k)) > tol) return false;
  return true;
}
}  // namespace

TEST(App, MouseDragsRobotOneAndTheRodInPlacementMode) {
  Harness h;
  h.app->enter_placement(perpendicular_start(0, 1, 0));  // robot 1 at (1, 1), robot 2 at (-1, 1)
  h.frame_at({3, 3}, false);  // lay out the scene
  // Press on robot 1, move it up in small steps, release.
  h.frame_at({1, 1}, false);
  h.frame_at({1, 1}, true);
  for (int i = 1; i <= 10; ++i) h.frame_at({1, 1 + 0.2 * i}, true);
  h.frame_at({1, 3}, false);
  InitialCondition ic = h.app->placement();
  auto c = robot_centres(h.config.task, ic.x, ic.y, ic.phi);
  EXPECT_NEAR(c[1].x, -1, 1e-6);  // robot 2 stayed put
  EXPECT_NEAR(c[1].y, 1, 1e-6);
  EXPECT_NEAR(ic.phi, std::atan2(2.0, 2.0), 0.01);  // robot 1 swung towards (1, 3)
  EXPECT_FALSE(placement_problem(h.config.task, ic).has_value());

  // Drag the rod by its middle into the east wall: robot 1 is then invalid,
  // and drawn in the invalid colour.
  const Vec2 mid{ic.x, ic.y};
  h.frame_at(mid, false);
  h.frame_at(mid, true);
  for (int i = 1; i <= 10; ++i) h.frame_at({mid.x + 0.45 * i, mid.y}, true);
  h.frame_at({mid.x + 4.5, mid.y}, false);
  ic = h.app->placement();
  EXPECT_NEAR(ic.x, mid.x + 4.5, 0.03);  // a pixel is 1/40 m
  const auto problem = placement_problem(h.config.task, ic);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->part, 0);
  c = robot_centres(h.config.task, ic.x, ic.y, ic.phi);
  const auto& img = h.frame_at({0, -3}, false);
  // Sample each disc 0.12 m behind its centre (the heading tick points forward).
  const Vec2 p1{c[0].x - 0.12 * std::cos(ic.theta1), c[0].y - 0.12 * std::sin(ic.theta1)};
  const Vec2 p2{c[1].x - 0.12 * std::cos(ic.theta2), c[1].y - 0.12 * std::sin(ic.theta2)};
  EXPECT_TRUE(near_colour(pixel(img, h.screen(p1)), ui::colors::kInvalid, 40)) << std::hex << pixel(img, h.screen(p1));
  EXPECT_TRUE(near_colour(pixel(img, h.screen(p2)), ui::colors::kRobot2, 40)) << std::hex << pixel(img, h.screen(p2));

  // The wheel over the rod turns it by 5° a notch.
  const InitialCondition before = ic;
  h.frame_at({ic.x - 0.5 * std::cos(ic.phi), ic.y - 0.5 * std::sin(ic.phi)}, false, 2.f);
  EXPECT_NEAR(wrap_angle(h.app->placement().phi - before.phi), 10 * kPi / 180, 1e-6);
}
