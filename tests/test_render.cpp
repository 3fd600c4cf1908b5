#include <gtest/gtest.h>

#include <filesystem>

#include "core/sim/env.h"
#include "core/sim/error.h"
#include "core/sim/scripted.h"
#include "ui/offscreen.h"
#include "ui/plot.h"
#include "ui/scene_view.h"
#include "ui/trajectory_figure.h"

using namespace rodcarry;

namespace {
ImU32 pixel(const std::vector<uint8_t>& img, int w, ImVec2 p) {
  const size_t i = (size_t(int(p.y)) * size_t(w) + size_t(int(p.x))) * 4;
  return IM_COL32(img[i], img[i + 1], img[i + 2], 255);
}
void expect_near_colour(ImU32 got, ImU32 want, int tol, const char* what) {
  for (int shift : {0, 8, 16})
    EXPECT_NEAR(int((got >> shift) & 0xFF), int((want >> shift) & 0xFF), tol) << what;
}
}  // namespace

TEST(Render, TrajectoryFigureShowsWallsAndRobotsWhereTheyAre) {
  TaskConfig t;
  Env env(t);
  ScriptedController sc(t);
  env.reset(perpendicular_start(0, 2, 0));
  while (!env.done()) env.step(sc.act(env.state()));
  TrialResult trial;
  trial.outcome = Outcome::Success;
  trial.trajectory = env.trajectory();
  const int w = 900, h = 700;
  ui::OffscreenRenderer r(w, h);
  float lh = 0;
  const auto& img = r.render([&] {
    ui::draw_trajectory_figure(t, trial, "test");
    lh = ImGui::GetTextLineHeight();
  });
  ASSERT_EQ(img.size(), size_t(w) * h * 4);
  // The same transform the figure uses (no Q plot: the scene fills the image).
  const ui::SceneTransform tf = ui::fit_scene(t, ImVec2(10, lh + 14), ImVec2(w - 10, h - 14));
  expect_near_colour(pixel(img, w, tf.to_screen(5.5, 0)), ui::colors::kWall, 2, "east wall");
  expect_near_colour(pixel(img, w, tf.to_screen(-3.0, -5.5)), ui::colors::kWall, 2, "south wall");
  expect_near_colour(pixel(img, w, tf.to_screen(0, -5.5)), ui::colors::kFloor, 30, "doorway is open floor");
  const Frame& end = trial.trajectory.back();
  // Just off the centre (the heading tick is white): solid robot colours at the end.
  const double dx = 0.12;
  expect_near_colour(pixel(img, w, tf.to_screen(end.robots[0].x + dx, end.robots[0].y + dx)), ui::colors::kRobot1, 25, "robot 1 at the end");
  expect_near_colour(pixel(img, w, tf.to_screen(end.robots[1].x + dx, end.robots[1].y + dx)), ui::colors::kRobot2, 25, "robot 2 at the end");
  // A pale robot-1 tint at the start: bluer than it is red.
  const ImU32 s = pixel(img, w, tf.to_screen(trial.trajectory.front().robots[0].x + dx, trial.trajectory.front().robots[0].y - dx));
  EXPECT_GT(int((s >> 16) & 0xFF), int(s & 0xFF) + 20) << "robot 1 at the start";
}

TEST(Render, SizeAndOutputAreChecked) {
  int w = 0, h = 0;
  ui::parse_size("1200x900", w, h);
  EXPECT_EQ(w, 1200);
  EXPECT_EQ(h, 900);
  EXPECT_THROW(ui::parse_size("0x0", w, h), InputError);
  EXPECT_THROW(ui::parse_size("100000x100000", w, h), InputError);
  EXPECT_THROW(ui::parse_size("12x", w, h), InputError);
  std::vector<uint8_t> px(64 * 64 * 4, 255);
  EXPECT_THROW(ui::write_png("/nonexistent/dir/x.png", 64, 64, px), InputError);
  const auto path = (std::filesystem::temp_directory_path() / "rodcarry_render_test.png").string();
  ui::write_png(path, 64, 64, px);
  EXPECT_GT(std::filesystem::file_size(path), 50u);
}

TEST(Plot, NiceTicks) {
  auto t = ui::nice_ticks(0, 100, 5);
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.front(), 0);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 20);
  t = ui::nice_ticks(-0.13, 0.41, 4);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 0.1);
}
