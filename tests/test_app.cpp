// The app end to end, off-screen: synthetic mouse events fed to ImGui drag and
// rotate the robots in placement mode, and the pixels show the result.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <thread>

#include "core/learn/session.h"
#include "core/sim/presets.h"
#include "core/sim/progress.h"
#include "core/sim/scripted.h"
#include "core/sim/stats.h"
#include "tests/scratch.h"
#include "ui/app.h"
#include "ui/fonts.h"
#include "ui/key_taps.h"
#include "ui/offscreen.h"
#include "ui/window.h"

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
// The first recorded branch of episode `id` (null: none yet).
std::shared_ptr<const EpisodeRecord> recorded_branch_of(const Snapshot& s, uint64_t id) {
  for (const auto& r : s.recorded)
    if (r->branch_of == id) return r;
  return nullptr;
}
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
  h.frame_at({3, 3}, false);                             // lay out the scene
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
  EXPECT_TRUE(near_colour(pixel(img, h.screen(p1)), ui::colors::kInvalid, 40))
      << std::hex << pixel(img, h.screen(p1));
  EXPECT_TRUE(near_colour(pixel(img, h.screen(p2)), ui::colors::kRobot2, 40))
      << std::hex << pixel(img, h.screen(p2));

  // The wheel over the rod turns it by 5° a notch.
  const InitialCondition before = ic;
  h.frame_at({ic.x - 0.5 * std::cos(ic.phi), ic.y - 0.5 * std::sin(ic.phi)}, false, 2.f);
  EXPECT_NEAR(wrap_angle(h.app->placement().phi - before.phi), 10 * kPi / 180, 1e-6);
}

namespace {
// The app with its session running, and clicks on named widgets.
struct Live {
  Config config;
  Session session;
  ui::OffscreenRenderer renderer;
  std::unique_ptr<ui::App> app;
  // (Pixels of a size other than 1280 × 800 are not read by pixel().)
  explicit Live(Config c = Config{}, SessionOptions o = SessionOptions{},
                ui::AppOptions a = ui::AppOptions{}, ImVec2 size = ImVec2(1280, 800))
      : config(c), session(c, o), renderer(int(size.x), int(size.y)) {
    session.load_model(std::string(RODCARRY_SOURCE_DIR) + "/assets/models/homogeneous");
    session.start();
    app = std::make_unique<ui::App>(session, config, a);
    frame(ImVec2(-10, -10), false);
  }
  ~Live() { session.stop(); }
  const std::vector<uint8_t>& frame(ImVec2 mouse, bool down) {
    ImGuiIO& io = renderer.io();
    io.MousePos = mouse;
    io.MouseDown[0] = down;
    io.MouseWheel = 0;
    const auto& image = renderer.render([&] { app->frame(); });
    if (app->wants_pixels())
      app->take_pixels(image, 1280, 800);  // as the window does (a recording)
    return image;
  }
  // Watches episodes as fast as possible until one of more than 60 steps is
  // recorded (within 60 s), then pauses: that episode (null: none in time).
  std::shared_ptr<const EpisodeRecord> finished_episode() {
    session.command([](PendingCommands& p) { p.speed = 0; });
    if (!wait(
            [](const Snapshot& s) {
              return !s.recorded.empty() && s.recorded.front()->frames.size() > 60;
            },
            60))
      return nullptr;
    session.command([](PendingCommands& p) { p.pause = true; });
    return session.snapshot()->recorded.front();
  }
  void click(const std::string& widget) {
    const auto it = app->widget_rects().find(widget);
    if (it == app->widget_rects().end()) {
      ADD_FAILURE() << "no widget \"" << widget << "\" drawn last frame";
      return;
    }
    const auto r = it->second;
    const ImVec2 c(0.5f * (r.min.x + r.max.x), 0.5f * (r.min.y + r.max.y));
    frame(c, false);
    frame(c, true);
    frame(c, false);
  }
  template <class P>
  bool wait(P pred, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      // The snapshot is taken before the frame, so the app (which takes its
      // own at the start of the frame) has seen at least what `pred` sees:
      // a record that satisfies it can be selected in the app.
      const auto seen = session.snapshot();
      frame(ImVec2(-10, -10), false);
      if (pred(*seen)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
};
}  // namespace

TEST(App, ClickingACaseButtonMovesNoWidgetBelowIt) {
  Live h;
  h.click("tab Placement");
  const auto before = h.app->widget_rects();
  ASSERT_TRUE(before.count("case 3"));
  const float below = before.at("case 3").max.y;
  h.click("case 3");
  EXPECT_TRUE(h.app->placing());
  h.frame(ImVec2(-10, -10), false);
  const auto after = h.app->widget_rects();
  int checked = 0;
  for (const auto& [name, r] : before) {
    if (r.min.y < below) continue;
    ASSERT_TRUE(after.count(name)) << name << " is gone";
    EXPECT_EQ(after.at(name).min.x, r.min.x) << name;
    EXPECT_EQ(after.at(name).min.y, r.min.y) << name;
    ++checked;
  }
  EXPECT_GE(checked, 3);
  // Nor did anything above move.
  EXPECT_EQ(after.at("sliders").min.y, before.at("sliders").min.y);
}

TEST(App, ThePlotTabsAndOptionsStayInsideThePanel) {
  // At 150 % in a 1280 × 800 window the panel is too narrow for the
  // plots side by side: one at a time, the curves' options on rows of their
  // own, never past the edge. 200 % is for large screens: there in 1920 × 1200.
  const std::vector<std::string> wide = {"plot tab Training curves",
                                         "plot tab Runs",
                                         "plot tab Model versions",
                                         "curve",
                                         "x axis",
                                         "smoothing"},
                                 compact = {"plot tab", "curve", "x axis", "smoothing"};
  int rows_at_150 = 0;
  for (int scale = 0; scale < int(std::size(ui::kUiScales)); ++scale) {
    const bool large = ui::kUiScales[scale] > 1.5f;
    ui::AppOptions o;
    o.ui_scale = scale;
    Live h(Config{}, SessionOptions{}, o, large ? ImVec2(1920, 1200) : ImVec2(1280, 800));
    const ui::App& app = *h.app;
    const bool one_at_a_time = app.widget_rects().count("plots curves") > 0;
    EXPECT_EQ(one_at_a_time, ui::kUiScales[scale] == 1.5f)
        << "at UI scale " << ui::kUiScales[scale];
    if (one_at_a_time) {
      h.click("plots curves");
      h.frame(ImVec2(-10, -10), false);
    }
    const auto& items = one_at_a_time ? compact : wide;
    const auto& r = app.widget_rects();
    const float edge = r.at("plots").max.x, start = r.at(items.front()).min.x;
    EXPECT_GE(start, r.at("plots").min.x - 0.5f);
    std::vector<float> rows;
    for (const auto& name : items) {
      EXPECT_LE(r.at(name).max.x, edge + 0.5f) << name << " at UI scale " << ui::kUiScales[scale];
      EXPECT_GE(r.at(name).min.x, start - 0.5f) << name << " at UI scale " << ui::kUiScales[scale];
      if (std::find(rows.begin(), rows.end(), r.at(name).min.y) == rows.end())
        rows.push_back(r.at(name).min.y);
    }
    for (size_t i = 0; i < items.size(); ++i)
      for (size_t j = i + 1; j < items.size(); ++j) {
        const auto &a = r.at(items[i]), &b = r.at(items[j]);
        const bool apart =
            a.max.x <= b.min.x || b.max.x <= a.min.x || a.max.y <= b.min.y || b.max.y <= a.min.y;
        EXPECT_TRUE(apart) << items[i] << " overlaps " << items[j] << " at UI scale "
                           << ui::kUiScales[scale];
      }
    if (scale == 0) {
      EXPECT_EQ(rows.size(), 2u) << "at 100 %: the tabs, then the options in one row";
    }
    if (ui::kUiScales[scale] == 1.5f) rows_at_150 = int(rows.size());
  }
  EXPECT_LE(rows_at_150, 2) << "at 150 % in 1280 px: the curves' options in a row or two";
}

namespace {
// A training small enough for a test: short episodes, a small memory, no demonstrations.
Config small_training() {
  Config c;
  c.train.num_envs = 4;
  c.train.demo_envs = 0;
  c.train.batch = 32;
  c.train.learning_starts = 200;
  c.train.replay_size = 20000;
  c.train.select_every = 0;
  c.task.horizon = 60;  // many short episodes
  return c;
}
// The same with one member, and a run directory of that name, emptied.
Config small_one_member_training() {
  Config c = small_training();
  c.train.members = 1;
  return c;
}
SessionOptions fresh_run_dir(const std::string& name) {
  SessionOptions o;
  o.run_dir = scratch::path(name);
  return o;
}
}  // namespace

TEST(App, AReplaySlotKeepsItsEpisodeWhileTrainingRuns) {
  const Config c = small_training();
  const SessionOptions o = fresh_run_dir("app_replay");
  Live h(c, o);
  h.session.command([](PendingCommands& p) { p.start_training = Algo::Homogeneous; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.recorded.size() >= 3; }, 30));
  const auto first = h.session.snapshot()->recorded.front();
  h.app->select_replay(first->id);
  ASSERT_EQ(h.app->replayed_record(), first->id);
  const int64_t episode = first->training_episode;
  const size_t frames = first->frames.size();
  EXPECT_GT(episode, 0);
  // Training goes on and the list turns over (8 kept): the slot still shows that episode.
  const uint64_t newest = h.session.snapshot()->recorded.back()->id;
  ASSERT_TRUE(h.wait([&](const Snapshot& s) { return s.recorded.front()->id > newest; }, 60));
  EXPECT_EQ(h.app->replayed_record(), first->id);
  ASSERT_NE(h.app->replayed(), nullptr);
  EXPECT_EQ(h.app->replayed()->training_episode, episode);
  EXPECT_EQ(h.app->replayed()->frames.size(), frames);
}

TEST(App, DeltaQHasItsOwnPlotAndSpansItsHeight) {
  // Running ΔQ (about 5) beside Q (about 300) was a flat line at zero: it has
  // its own plot and axis now.
  Live h;
  h.session.command([](PendingCommands& p) { p.speed = 0; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return !s.recorded.empty(); }, 60));
  const auto rec = h.session.snapshot()->recorded.front();
  double lo = 1e9, hi = -1e9;
  DeltaQ acc;
  for (const auto& q : rec->max_q) {
    acc.add(q[0], q[1]);
    lo = std::min(lo, acc.mean()), hi = std::max(hi, acc.mean());
  }
  ASSERT_GT(hi - lo, 0.5) << "the episode's ΔQ should vary for this test";
  h.app->select_replay(rec->id);
  ASSERT_EQ(h.app->replayed_record(), rec->id);
  const auto& img = h.frame(ImVec2(-10, -10), false);
  const ui::PlotLayout& d = h.app->delta_q_plot();
  const ImU32 dq = IM_COL32(120, 60, 170, 255);
  int top = 100000, bottom = -1;
  for (int y = int(d.area_min.y) + 1; y < int(d.area_max.y); ++y)
    for (int x = int(d.area_min.x) + 1; x < int(d.area_max.x); ++x) {
      const ImU32 p = pixel(img, ImVec2(float(x), float(y)));
      if (near_colour(p, dq, 30)) top = std::min(top, y), bottom = std::max(bottom, y);
    }
  ASSERT_GE(bottom, 0) << "no ΔQ curve drawn";
  EXPECT_GE(float(bottom - top), 0.3f * (d.area_max.y - d.area_min.y));
}

TEST(App, ButtonsWhoseLabelsChangeMoveNothingBesideThem) {
  const SessionOptions o = fresh_run_dir("app_buttons");
  Live h(small_one_member_training(), o);
  h.session.command([](PendingCommands& p) { p.speed = 5; });  // watching at ×5 before the run
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.speed == 5; }, 30));
  const auto before = h.app->widget_rects();
  // Start training → Stop, and Pause stays under the mouse that clicked Start.
  h.click("start");
  ASSERT_TRUE(h.wait(
      [](const Snapshot& s) { return s.has_trainer && s.activity == Activity::Training; }, 30));
  auto after = h.app->widget_rects();
  EXPECT_EQ(after.at("start").max.x, before.at("start").max.x);
  EXPECT_EQ(after.at("pause").min.x, before.at("pause").min.x);
  EXPECT_EQ(after.at("reset").min.x, before.at("reset").min.x);
  // Pause → Resume: Step, Reset and New episode stay.
  h.click("pause");
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Paused; }, 30));
  after = h.app->widget_rects();
  EXPECT_EQ(after.at("pause").max.x, before.at("pause").max.x);
  EXPECT_EQ(after.at("reset").min.x, before.at("reset").min.x);
  // Stop says so at once, and gives way to the session's word when the run is saved.
  h.click("start");
  EXPECT_EQ(h.app->message().rfind("stopping", 0), 0u) << h.app->message();
  // While the run writes its files the session says it is stopping (Stop is off then), and no
  // longer once it ended.
  bool seen_stopping = false;
  auto last = h.session.snapshot();
  for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
       last->has_trainer && std::chrono::steady_clock::now() < until; last = h.session.snapshot())
    seen_stopping = seen_stopping || last->stopping;
  EXPECT_TRUE(seen_stopping);
  EXPECT_FALSE(last->stopping);
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return !s.has_trainer; }, 60));
  h.frame(ImVec2(-10, -10), false);
  EXPECT_TRUE(h.app->message().empty()) << h.app->message();
  EXPECT_NE(h.session.snapshot()->status.find("training stopped"), std::string::npos)
      << h.session.snapshot()->status;
  // The speed of before the run (×5; the run trained as fast as possible) is back for watching the
  // trained model.
  EXPECT_EQ(h.session.snapshot()->speed, 5);
  std::filesystem::remove_all(o.run_dir);
}

TEST(App, APausedEpisodeIsPulledAStepAtATimeAndTheViewStays) {
  Live h;
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.live.frames.size() > 5; }, 30));
  h.click("pause");
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Paused; }, 30));
  const auto paused = h.session.snapshot();
  ASSERT_EQ(paused->live.outcome, Outcome::Running);
  const size_t frames = paused->live.frames.size();
  const Pose2 r1 = paused->live.frames.back().robots[0];
  const ImVec2 origin = h.app->scene_transform().to_screen(0, 0);
  // Press on robot 1 and drag it 1 m sideways, holding.
  auto at = [&](double x, double y) { return h.app->scene_transform().to_screen(x, y); };
  h.frame(at(r1.x, r1.y), false);
  h.frame(at(r1.x, r1.y), true);
  for (int i = 1; i <= 5; ++i) h.frame(at(r1.x + 0.2 * i, r1.y), true);
  // The view did not pan, and the episode did not move while paused.
  EXPECT_EQ(h.app->scene_transform().to_screen(0, 0).x, origin.x);
  EXPECT_EQ(h.app->scene_transform().to_screen(0, 0).y, origin.y);
  EXPECT_EQ(h.session.snapshot()->live.frames.size(), frames);
  // One step (→) with the hand on: the step is a pulled one.
  h.session.command([](PendingCommands& c) { c.single_step = true; });
  const auto held = at(r1.x + 1.0, r1.y);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (h.session.snapshot()->live.frames.size() == frames &&
         std::chrono::steady_clock::now() < end)
    h.frame(held, true);
  const auto stepped = h.session.snapshot();
  ASSERT_EQ(stepped->live.frames.size(), frames + 1);
  ASSERT_FALSE(stepped->live.perturbed.empty());
  EXPECT_EQ(stepped->live.perturbed.back(), 1);
  EXPECT_EQ(stepped->activity, Activity::Paused);
  h.frame(held, false);  // release
}

TEST(App, TheReplayListHoldsStillUnderTheMouse) {
  const SessionOptions o = fresh_run_dir("app_replay_hold");
  Live h(small_one_member_training(), o);
  h.session.command([](PendingCommands& p) { p.start_training = Algo::Homogeneous; });
  h.click("tab Replay");
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.recorded.size() >= 3; }, 30));
  const auto& r = h.app->widget_rects().at("replay newest row");
  const ImVec2 at(0.5f * (r.min.x + r.max.x), 0.5f * (r.min.y + r.max.y));
  // The mouse comes onto the tab above the list, on its way to a row: the
  // rows are those of now.
  const auto& above = h.app->widget_rects().at("replay recent");
  const ImVec2 on_the_way(above.max.x + 4, 0.5f * (above.min.y + above.max.y));
  h.frame(on_the_way, false);
  const uint64_t newest0 = h.app->replay_rows().back()->id;
  // Many episodes finish while it is there, then on the list.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (h.session.snapshot()->recorded.back()->id < newest0 + 5 &&
         std::chrono::steady_clock::now() < end)
    h.frame(on_the_way, false);
  ASSERT_GE(h.session.snapshot()->recorded.back()->id, newest0 + 5);
  EXPECT_EQ(h.app->replay_rows().back()->id, newest0);
  while (h.session.snapshot()->recorded.back()->id < newest0 + 10 &&
         std::chrono::steady_clock::now() < end)
    h.frame(at, false);
  ASSERT_GE(h.session.snapshot()->recorded.back()->id, newest0 + 10);
  // The line under the list says how many wait (what the session lists now
  // that is newer than the rows shown).
  h.frame(at, false);
  {
    const auto seen = h.app->snapshot();
    const auto newer = std::count_if(seen->recorded.begin(), seen->recorded.end(),
                                     [&](const auto& e) { return e->id > newest0; });
    EXPECT_EQ(h.app->replay_waiting(), size_t(newer));
    EXPECT_GE(newer, 8);
  }
  // A press of several frames while more episodes finish (the pressed row is the active item).
  const uint64_t pressed_at = h.session.snapshot()->recorded.back()->id;
  const auto press_end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (h.session.snapshot()->recorded.back()->id < pressed_at + 3 &&
         std::chrono::steady_clock::now() < press_end)
    h.frame(at, true);
  ASSERT_GE(h.session.snapshot()->recorded.back()->id, pressed_at + 3);
  h.frame(at, false);
  // The click took the row that was newest when the mouse came onto the tab.
  EXPECT_EQ(h.app->replayed_record(), newest0);
  // Away from the list, it shows the newest episodes again.
  h.frame(ImVec2(-10, -10), false);
  h.frame(ImVec2(-10, -10), false);
  const uint64_t now_newest = h.app->snapshot()->recorded.back()->id;  // as last drawn
  const auto& r2 = h.app->widget_rects().at("replay newest row");
  h.frame(ImVec2(0.5f * (r2.min.x + r2.max.x), 0.5f * (r2.min.y + r2.max.y)), true);
  h.frame(ImVec2(0.5f * (r2.min.x + r2.max.x), 0.5f * (r2.min.y + r2.max.y)), false);
  EXPECT_GE(h.app->replayed_record(), now_newest);
  std::filesystem::remove_all(o.run_dir);
}

TEST(App, AReplayPlaysAtRealTimeAndItsRecordingHoldsEveryStep) {
  const std::string out = scratch::path("app_play");
  std::filesystem::create_directories(out);
  ui::AppOptions a;
  a.output_dir = out;
  Live h(Config{}, SessionOptions{}, a);
  const auto ep = h.finished_episode();
  ASSERT_TRUE(ep);
  const int last = int(ep->frames.size()) - 1;
  h.app->select_replay(ep->id);
  h.click("tab Replay");
  h.click("replay play");
  ASSERT_TRUE(h.app->replay_playing());
  // One second of frames (1/60 s each) moves it 20 steps: a control period (0.05 s) a step.
  const int from = h.app->replay_step();
  for (int i = 0; i < 60; ++i) h.frame(ImVec2(-10, -10), false);
  EXPECT_NEAR(h.app->replay_step() - from, 20, 1);
  // It runs to the last step and stops there.
  for (int i = 0; i < 4 * last && h.app->replay_playing(); ++i) h.frame(ImVec2(-10, -10), false);
  EXPECT_FALSE(h.app->replay_playing());
  EXPECT_EQ(h.app->replay_step(), last);
  // Recording, Play starts it over and takes a frame per step: every step is
  // in the video, however slowly the frames are drawn (here 5 a second).
  h.renderer.set_frame_time(0.2f);
  h.click("record");
  h.click("replay play");
  ASSERT_TRUE(h.app->replay_playing());
  for (int i = 0; i < 2 * last && h.app->replay_playing(); ++i) h.frame(ImVec2(-10, -10), false);
  EXPECT_FALSE(h.app->replay_playing());
  h.click("record");  // Stop rec.
  // The frame of the last step shown before Play, then steps 0 to last.
  const std::string want = "(" + std::to_string(last + 2) + " frames)";
  EXPECT_NE(h.app->message().find(want), std::string::npos)
      << h.app->message() << " (wanted " << want << ")";
  int videos = 0;
  for (const auto& f : std::filesystem::directory_iterator(out))
    videos += f.path().extension() == ".mp4" && std::filesystem::file_size(f.path()) > 1000;
  EXPECT_EQ(videos, 1);
}

TEST(App, PlacingByHandStartsFromThePoseOnScreen) {
  Live h;
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.live.frames.size() > 20; }, 30));
  h.click("pause");
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Paused; }, 30));
  h.click("tab Placement");
  const auto paused = h.session.snapshot();
  const Frame f = paused->live.frames.back();
  ASSERT_NE(f.robots[0].theta, h.app->placement().theta1)
      << "the episode has moved off the last placement";
  h.click("place checkbox");
  ASSERT_TRUE(h.app->placing());
  const InitialCondition& p = h.app->placement();
  EXPECT_EQ(p.x, f.rod.x);
  EXPECT_EQ(p.y, f.rod.y);
  EXPECT_EQ(p.phi, f.rod.theta);
  EXPECT_EQ(p.theta1, f.robots[0].theta);
  EXPECT_EQ(p.theta2, f.robots[1].theta);
}

TEST(App, TheRunsTabPlotsTheCurveChosenInTheMenu) {
  // A run's progress.csv with a reward that climbs from -100 to 300 while
  // every episode fails: the success curve stays on [0, 1], the reward's
  // axis spans the rewards.
  const std::string dir = scratch::path("app_runs_curve");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/progress.csv");
    f << progress_header() << "\n";
    for (int i = 1; i <= 200; ++i) {
      EpisodeRow r;
      r.episode = i, r.step = 100 * i;
      r.avg_return = -100 + 2.0 * i;
      r.epsilon = 1.0 - 0.004 * i;
      r.delta_q = std::nan("");  // as a centralized run writes it
      f << progress_line(r) << "\n";
    }
  }
  Live h;
  h.app->add_runs(dir);
  h.click("plot tab Runs");
  h.app->choose_curve(1);  // success
  h.frame(ImVec2(-10, -10), false);
  EXPECT_NEAR(h.app->curves_plot().y_min, 0, 0.1);  // [0, 1] and a margin
  EXPECT_NEAR(h.app->curves_plot().y_max, 1, 0.1);
  EXPECT_EQ(h.app->curves_plot().texts.front().text.rfind("success rate", 0), 0u)
      << h.app->curves_plot().texts.front().text;
  h.app->choose_curve(0);  // reward
  h.frame(ImVec2(-10, -10), false);
  EXPECT_LE(h.app->curves_plot().y_min, -95);
  EXPECT_GE(h.app->curves_plot().y_max, 295);
  EXPECT_EQ(h.app->curves_plot().texts.front().text, "averaged total reward R_m")
      << "one run: no word of seeds or bands";
  // Hovered: a cursor line at the point the tooltip reads (the reward after
  // episode k is -100 + 2k at 100 k interactions), a dot on the curve there.
  {
    const ui::PlotLayout l = h.app->curves_plot();
    const ImVec2 mouse(l.area_min.x + 0.4f * (l.area_max.x - l.area_min.x),
                       0.5f * (l.area_min.y + l.area_max.y));
    h.frame(mouse, false);
    const auto& img = h.frame(mouse, false);
    const float at = h.app->curve_cursor();
    ASSERT_TRUE(std::isfinite(at));
    EXPECT_NEAR(at, mouse.x, 0.02f * (l.area_max.x - l.area_min.x)) << "the nearest point";
    const double step =
        l.x_min + (l.x_max - l.x_min) * (at - l.area_min.x) / (l.area_max.x - l.area_min.x);
    const double reward = -100 + 2.0 * (step / 100);
    const float dot_y = l.area_max.y - float((reward - l.y_min) / (l.y_max - l.y_min)) *
                                           (l.area_max.y - l.area_min.y);
    EXPECT_TRUE(
        near_colour(pixel(img, ImVec2(at, l.area_min.y + 4)), IM_COL32(90, 90, 90, 255), 60))
        << std::hex << pixel(img, ImVec2(at, l.area_min.y + 4));
    EXPECT_FALSE(
        near_colour(pixel(img, ImVec2(at + 6, l.area_min.y + 4)), IM_COL32(90, 90, 90, 255), 60))
        << "one line, not a band";
    // The dot: a disc of the curve's colour about the point, where neither the
    // thin curve (it rises to the right) nor the cursor line passes.
    const ImU32 in_dot = pixel(img, ImVec2(at - 2, dot_y - 2));
    EXPECT_FALSE(near_colour(in_dot, IM_COL32(255, 255, 255, 255), 40))
        << "the dot on the curve " << std::hex << in_dot;
    EXPECT_TRUE(
        near_colour(pixel(img, ImVec2(at - 2, dot_y - 12)), IM_COL32(255, 255, 255, 255), 40))
        << "and nothing above it";
    h.frame(ImVec2(-10, -10), false);
    EXPECT_TRUE(std::isnan(h.app->curve_cursor())) << "gone with the mouse";
  }
  // A curve the run has no values of: its legend entry says why.
  h.app->choose_curve(2);  // ΔQ
  h.frame(ImVec2(-10, -10), false);
  bool said = false;
  for (const auto& t : h.app->curves_plot().texts)
    said = said || t.text == "app_runs_curve (no ΔQ: one controller)";
  EXPECT_TRUE(said);
}

TEST(App, AnAngleFieldTurnsByDraggingAndAClickLeavesIt) {
  Live h;
  h.app->enter_placement({0, 0, 0, 0, 1.0});  // robot 2 heading 57.3°
  h.frame(ImVec2(-10, -10), false);
  const auto& r = h.app->widget_rects().at("robot 2 heading");
  const ImVec2 c(0.5f * (r.min.x + r.max.x), 0.5f * (r.min.y + r.max.y));
  // A click on the field (its middle, where a slider from -180 to 180 would put 0) leaves the
  // value.
  h.frame(c, false);
  h.frame(c, true);
  h.frame(c, false);
  EXPECT_NEAR(h.app->placement().theta2, 1.0, 1e-6);
  for (int i = 0; i < 30; ++i)
    h.frame(c, false);  // half a second: the next press is not a double-click (which types)
  // A drag of 40 px to the right turns it by 0.5° a pixel.
  h.frame(c, true);
  for (int i = 1; i <= 4; ++i) h.frame(ImVec2(c.x + 10 * i, c.y), true);
  h.frame(ImVec2(c.x + 40, c.y), false);
  EXPECT_NEAR(h.app->placement().theta2 * 180 / kPi, 57.3 + 20, 3);
  // Dragged on past 180° it turns on to -180° and below, wrapped.
  h.app->enter_placement({0, 0, 0, 0, 175 * kPi / 180});
  for (int i = 0; i < 30; ++i) h.frame(c, false);
  h.frame(c, true);
  for (int i = 1; i <= 4; ++i) h.frame(ImVec2(c.x + 10 * i, c.y), true);
  h.frame(ImVec2(c.x + 40, c.y), false);
  EXPECT_NEAR(h.app->placement().theta2 * 180 / kPi, 175 + 20 - 360, 3);
}

TEST(App, TheSceneFitsAboveItsCaption) {
  // Fitted, the floor beyond the doorway (where a finished episode's robots
  // are) ends above the caption's band: nothing of the scene is under it.
  Live h;
  h.click("fit");
  h.frame(ImVec2(-10, -10), false);
  const TaskConfig& t = h.config.task;
  const double o = t.room_half_size + t.wall_thickness;
  const float floor_end = h.app->scene_transform().to_screen(0, -o - ui::floor_below(t)).y;
  const auto& caption = h.app->widget_rects().at("caption");
  EXPECT_LE(floor_end, caption.min.y + 0.5f);
  EXPECT_GT(floor_end, caption.min.y - 30) << "and it uses the height above it";
}

TEST(App, TheFollowViewShowsRobotsLargeEnoughToGrabAndKeepsThemOnScreen) {
  // By default, at 100 % in a 1280×800 window: a robot disc at least 24 px
  // across, measured in the pixels; the assembly inside the view wherever it
  // is placed, and the view never past the room's walls and floor.
  Harness h;
  const TaskConfig& t = h.config.task;
  const double o = t.room_half_size + t.wall_thickness;
  for (const InitialCondition& ic :
       {perpendicular_start(0, 3.5, 0.3), perpendicular_start(-3, -4, 0.2),
        perpendicular_start(3.2, 0.5, 1.2)}) {
    h.app->enter_placement(ic);
    h.frame_at({20, 20}, false);
    const auto& img = h.frame_at({20, 20}, false);
    const ui::SceneTransform tf = h.app->scene_transform();
    EXPECT_GE(2 * t.robot_radius * tf.scale, 24.f);
    const auto& caption = h.app->widget_rects().at("caption");
    const auto c = robot_centres(t, ic.x, ic.y, ic.phi);
    for (int r = 0; r < 2; ++r) {
      const double th = r == 0 ? ic.theta1 : ic.theta2;
      const ImVec2 centre = h.screen(c[size_t(r)]);
      EXPECT_GT(centre.y, tf.to_screen(0, o).y - 1);  // the north wall's outer face shows
      EXPECT_LT(centre.y + 12, caption.min.y) << "robot " << r + 1 << " above the caption";
      // Behind the centre (away from the heading tick, between the wheels):
      // the disc's fill 10.5 px out, and 12.5 px out still the disc (its
      // outline), not the floor: it is at least 24 px across.
      auto behind = [&](float px) {
        return pixel(
            img, ImVec2(centre.x - px * float(std::cos(th)), centre.y + px * float(std::sin(th))));
      };
      const ImU32 want = r == 0 ? ui::colors::kRobot1 : ui::colors::kRobot2;
      EXPECT_TRUE(near_colour(behind(10.5f), want, 40))
          << "robot " << r + 1 << std::hex << " " << behind(10.5f);
      EXPECT_FALSE(near_colour(behind(12.5f), ui::colors::kFloor, 30))
          << "robot " << r + 1 << std::hex << " " << behind(12.5f);
      EXPECT_TRUE(near_colour(behind(16.f), ui::colors::kFloor, 10)) << "and no larger";
    }
    EXPECT_GE(tf.to_screen(0, -o - ui::floor_below(t)).y, caption.min.y - 0.5f)
        << "the view ends at the floor's end at the lowest";
  }
  // Fit view shows the whole room again.
  const auto& r = h.app->widget_rects().at("fit");
  const Vec2 fit_at{h.app->scene_transform().to_world_x(0.5f * (r.min.x + r.max.x)),
                    h.app->scene_transform().to_world_y(0.5f * (r.min.y + r.max.y))};
  h.frame_at(fit_at, false);
  h.frame_at(fit_at, true);
  h.frame_at(fit_at, false);
  h.frame_at({20, 20}, false);
  EXPECT_LT(2 * t.robot_radius * h.app->scene_transform().scale, 20.f);
  EXPECT_NEAR(h.app->scene_transform().to_screen(0, -o - ui::floor_below(t)).y,
              h.app->widget_rects().at("caption").min.y, 30);
}

TEST(App, ARunFromACaseIsNamedAfterTheCaseAndAnEditedOneIsNot) {
  // Case 3 placed by its button and run: the replay list and the status name
  // it. Moved a little first, it is a placed start of the user's.
  Live h;
  h.session.command([](PendingCommands& p) { p.speed = 0; });
  h.click("tab Placement");
  h.click("case 3");
  ASSERT_TRUE(h.app->placing());
  h.click("run from here");
  ASSERT_TRUE(h.wait(
      [](const Snapshot& s) { return !s.recorded.empty() && s.activity == Activity::Paused; }, 60));
  auto snap = h.session.snapshot();
  EXPECT_NE(snap->recorded.back()->source.find(", from case 3"), std::string::npos)
      << snap->recorded.back()->source;
  EXPECT_EQ(snap->status.rfind("case 3 ended in ", 0), 0u) << snap->status;
  const size_t runs = snap->recorded.size();
  h.click("case 3");
  InitialCondition moved = h.app->placement();
  moved.x += 0.05;
  h.app->enter_placement(moved);
  h.frame(ImVec2(-10, -10), false);
  h.click("run from here");
  ASSERT_TRUE(h.wait(
      [&](const Snapshot& s) { return s.recorded.size() > runs && s.activity == Activity::Paused; },
      60));
  snap = h.session.snapshot();
  EXPECT_NE(snap->recorded.back()->source.find(", from the placed start"), std::string::npos)
      << snap->recorded.back()->source;
  EXPECT_EQ(snap->recorded.back()->source.find("case"), std::string::npos)
      << snap->recorded.back()->source;
}

TEST(App, PlacingAgainAfterAPlacedRunStartsFromThatStart) {
  // The policy run from a placed start ends out of the room; ticking the box
  // then gives back the start it ran from, to edit and run again.
  Live h;
  h.session.command([](PendingCommands& p) { p.speed = 0; });
  const InitialCondition start = perpendicular_start(-1.5, 1.0, 0.4);
  h.app->enter_placement(start);
  h.frame(ImVec2(-10, -10), false);
  h.click("run from here");
  EXPECT_FALSE(h.app->placing());
  ASSERT_TRUE(h.wait(
      [](const Snapshot& s) {
        return s.live.outcome != Outcome::Running && s.live.frames.size() > 10;
      },
      60));
  h.frame(ImVec2(-10, -10), false);
  h.click("place checkbox");
  ASSERT_TRUE(h.app->placing());
  EXPECT_NEAR(h.app->placement().x, start.x, 1e-6);
  EXPECT_NEAR(h.app->placement().y, start.y, 1e-6);
  EXPECT_NEAR(h.app->placement().phi, start.phi, 1e-6);
  EXPECT_NEAR(h.app->placement().theta1, start.theta1, 1e-6);
  EXPECT_NEAR(h.app->placement().theta2, start.theta2, 1e-6);
}

namespace {
// Keys as the window delivers them: GLFW's events through the KeyTaps filter
// into io.KeysDown (what ImGui's GLFW backend does with them), one frame at a
// time; the app reads them as in the window.
struct Keys {
  Live& h;
  ui::KeyTaps taps{[this](const ui::KeyTaps::Event& e) {
    h.renderer.io().KeysDown[e.key] = e.action == ui::KeyTaps::kPress;
  }};
  explicit Keys(Live& live) : h(live) {}
  void frame() {
    h.frame(ImVec2(-10, -10), false);
    taps.after_frame();
  }
  void press(int key) { taps.feed({key, 0, ui::KeyTaps::kPress, 0}); }
  void release(int key) { taps.feed({key, 0, ui::KeyTaps::kRelease, 0}); }
  // Down together, then up together: a chord tapped within one poll.
  void tap(std::initializer_list<int> keys) {
    for (int k : keys) press(k);
    for (int k : keys) release(k);
  }
  template <class P>
  bool wait(P pred, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const auto seen = h.session.snapshot();
      frame();
      if (pred(*seen)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
};
// The keys of an action: ↑ or ↓ with ← or →, as arrows or as W/A/S/D.
std::vector<int> keys_of(int action, bool wasd) {
  const bool back = action == kBackwardLeft || action == kBackwardRight;
  const bool left = action == kForwardLeft || action == kBackwardLeft;
  if (wasd) return {back ? ui::kKeyS : ui::kKeyW, left ? ui::kKeyA : ui::kKeyD};
  return {back ? ui::kKeyDown : ui::kKeyUp, left ? ui::kKeyLeft : ui::kKeyRight};
}
int greedy(const float* q) { return int(std::max_element(q, q + 4) - q); }
}  // namespace

TEST(App, APersonDrivesRobotOneOutOfTheRoomFromCaseThreeWithThePolicyDrivingRobotTwo) {
  // The person: a driver who looks at the scene and steers robot 1 as the
  // scripted controller would (core/sim/scripted.h), pressing the keys of
  // that action, one press a step, while the homogeneous policy drives robot 2.
  Live h;
  Keys k(h);
  k.tap({'1'});  // take the wheel of robot 1
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return s.wheel == 0; }, 30));
  h.click("tab Placement");
  h.click("case 3");
  h.click("run from here");
  // With the wheel taken the run waits at its start for the driver.
  ASSERT_TRUE(k.wait(
      [](const Snapshot& s) {
        return s.activity == Activity::Paused && s.live.frames.size() == 1 &&
               s.status.find("case 3") != std::string::npos;
      },
      30));
  ScriptedController person(h.config.task);
  person.reset();
  std::vector<int> pressed;
  for (int step = 0; step < h.config.task.horizon; ++step) {
    const auto s = h.session.snapshot();
    if (s->live.outcome != Outcome::Running) break;
    ASSERT_EQ(int(s->live.frames.size()), step + 1);
    const Frame& f = s->live.frames.back();
    WorldState w;
    w.robots[0].pose = f.robots[0], w.robots[1].pose = f.robots[1], w.rod.pose = f.rod;
    const int a = person.act(w)[0];
    pressed.push_back(a);
    const auto chord = keys_of(a, step % 3 == 0);  // arrows mostly, W/A/S/D now and then
    for (int key : chord) k.press(key);
    for (int key : chord) k.release(key);
    ASSERT_TRUE(k.wait(
        [&](const Snapshot& x) {
          return int(x.live.frames.size()) > step + 1 || x.live.outcome != Outcome::Running;
        },
        30))
        << "step " << step;
  }
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return !s.recorded.empty(); }, 30));
  // The presses, as xdotool names them (the window's screenshot in docs/app.md replays them).
  std::string line;
  const char* names[] = {"Up+Left", "Up+Right", "Down+Left", "Down+Right"};
  for (int a : pressed) line += std::string(line.empty() ? "" : " ") + names[a];
  std::printf("keys: %s\n", line.c_str());
  const auto s = h.session.snapshot();
  const EpisodeRecord& rec = *s->recorded.back();
  EXPECT_EQ(rec.outcome, Outcome::Success) << rec.steps << " steps";
  EXPECT_NE(rec.source.find("from case 3, robot 1 driven by hand"), std::string::npos)
      << rec.source;
  ASSERT_EQ(rec.tape.actions.size(), pressed.size());
  ASSERT_EQ(rec.driven.size(), pressed.size());
  ASSERT_EQ(rec.action_q.size(), pressed.size() * 8);  // both robots' policy Q at every step
  for (size_t t = 0; t < pressed.size(); ++t) {
    EXPECT_EQ(rec.driven[t], 1) << "step " << t;                    // marked as driven
    EXPECT_EQ(rec.tape.actions[t][0], pressed[t]) << "step " << t;  // robot 1 followed the keys
    EXPECT_EQ(rec.tape.actions[t][1], greedy(&rec.action_q[t * 8 + 4]))  // robot 2: the policy
        << "step " << t;
  }
  // The person did not drive as the policy would have at every step: the Q
  // panel's greedy robot-1 action differs from the one driven somewhere.
  int other = 0;
  for (size_t t = 0; t < pressed.size(); ++t) other += greedy(&rec.action_q[t * 8]) != pressed[t];
  EXPECT_GT(other, 0);
  // A replay like any other: the scene marks the driven steps with a teal
  // band under robot 1's path (the floor seen through it), and none under robot 2's.
  h.click("tab Replay");
  h.click("fit");
  h.app->select_replay(rec.id);
  h.frame(ImVec2(-10, -10), false);
  const auto& img = h.frame(ImVec2(-10, -10), false);
  // Teal: green and blue alike and well above red (the floor is grey-beige,
  // robot 1's path blue, robot 2's orange, the rod grey).
  auto teal = [](ImU32 c) {
    return channel(c, 1) - channel(c, 0) > 25 && std::abs(channel(c, 1) - channel(c, 2)) < 25;
  };
  // Beside a point of a path (off its line, within the band's 4.5 px).
  auto banded = [&](const Pose2& p) {
    const ImVec2 at = h.app->scene_transform().to_screen(p.x, p.y);
    for (ImVec2 d : {ImVec2(3, 0), ImVec2(-3, 0), ImVec2(0, 3), ImVec2(0, -3)})
      if (teal(pixel(img, ImVec2(at.x + d.x, at.y + d.y)))) return true;
    return false;
  };
  // How far a point is from robot 1's path (robot 2 follows it through the doorway).
  auto off_path1 = [&](const Pose2& p) {
    double d = 1e9;
    for (const Frame& f : rec.frames)
      d = std::min(d, std::hypot(f.robots[0].x - p.x, f.robots[0].y - p.y));
    return d;
  };
  int teal1 = 0, teal2 = 0, looked1 = 0, looked2 = 0;
  for (size_t t = 10; t + 1 < rec.frames.size(); t += 15) {
    const Pose2 &p1 = rec.frames[t + 1].robots[0], &p2 = rec.frames[t + 1].robots[1];
    if (p1.y > -h.config.task.room_half_size) ++looked1, teal1 += banded(p1);
    if (off_path1(p2) > 0.4) ++looked2, teal2 += banded(p2);
  }
  EXPECT_GT(looked1, 5);
  EXPECT_GE(teal1, looked1 - 1);
  EXPECT_GT(looked2, 3);
  EXPECT_EQ(teal2, 0);
}

TEST(App, WithNoKeyHeldTheDrivenRobotHandsBackToThePolicyOrHoldsItsLastAction) {
  Live h;
  Keys k(h);
  k.tap({'2'});  // robot 2 this time
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return s.wheel == 1 && !s.wheel_hold; }, 30));
  // From the middle of the room, with room to drive; it waits paused, Space runs it.
  h.app->enter_placement(perpendicular_start(0, 1, 0));
  h.frame(ImVec2(-10, -10), false);
  h.click("run from here");
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return s.activity == Activity::Paused; }, 30));
  k.tap({' '});
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return s.activity == Activity::Watching; }, 30));
  auto last_driven = [](const Snapshot& s, size_t n, uint8_t who) {
    const auto& d = s.live.driven;
    if (d.size() < n) return false;
    return std::all_of(d.end() - long(n), d.end(), [&](uint8_t x) { return x == who; });
  };
  // ↑ and → held: robot 2 drives forward-right, step after step, marked.
  k.press(ui::kKeyUp);
  k.press(ui::kKeyRight);
  ASSERT_TRUE(k.wait(
      [&](const Snapshot& s) { return last_driven(s, 8, 2) && s.last_actions[1] == kForwardRight; },
      30));
  k.release(ui::kKeyUp);
  k.release(ui::kKeyRight);
  // Nothing held, "no key: policy": the policy drives it again.
  ASSERT_TRUE(k.wait([&](const Snapshot& s) { return last_driven(s, 8, 0); }, 30));
  // "no key: hold last": ↓ ← held a while, then nothing held: it keeps backing left.
  h.click("wheel hold");
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return s.wheel_hold; }, 30));
  k.press(ui::kKeyDown);
  k.press(ui::kKeyLeft);
  ASSERT_TRUE(k.wait(
      [&](const Snapshot& s) { return last_driven(s, 3, 2) && s.last_actions[1] == kBackwardLeft; },
      30));
  k.release(ui::kKeyDown);
  k.release(ui::kKeyLeft);
  ASSERT_TRUE(k.wait([](const Snapshot& s) { return s.wheel_input == WheelInput{}; }, 30));
  const size_t from = h.session.snapshot()->live.driven.size();
  ASSERT_TRUE(k.wait(
      [&](const Snapshot& s) {
        return s.live.outcome == Outcome::Running && s.live.driven.size() >= from + 10;
      },
      30));
  const auto s = h.session.snapshot();
  EXPECT_TRUE(last_driven(*s, 10, 2));
  EXPECT_EQ(s->last_actions[1], kBackwardLeft);
  // 2 again gives the wheel back: the policy drives both.
  k.tap({'2'});
  ASSERT_TRUE(k.wait([](const Snapshot& x) { return x.wheel == -1; }, 30));
  ASSERT_TRUE(k.wait([&](const Snapshot& x) { return last_driven(x, 5, 0); }, 30));
}

// The window's frame pacing (ui/window.h): full rate when watched or when
// its pixels are wanted, a quarter of it unfocused, 4 frames/s minimised.
TEST(Window, TheFrameRateFallsWhenNobodyWatchesAndNotWhileRecording) {
  EXPECT_DOUBLE_EQ(ui::frame_period(true, false, false), 1.0 / 60);
  EXPECT_DOUBLE_EQ(ui::frame_period(false, false, false), 1.0 / 15);
  EXPECT_DOUBLE_EQ(ui::frame_period(false, true, false), 1.0 / 4);
  EXPECT_DOUBLE_EQ(ui::frame_period(true, true, false), 1.0 / 4);  // minimised: not on screen
  for (bool focused : {false, true})
    for (bool iconified : {false, true})
      EXPECT_DOUBLE_EQ(ui::frame_period(focused, iconified, true), 1.0 / 60);
  // Calm (training, nobody acting): 8 a second (ui::kCalmFps); a recording still full rate.
  EXPECT_DOUBLE_EQ(ui::frame_period(true, false, false, true), 1.0 / 8);
  EXPECT_DOUBLE_EQ(ui::frame_period(true, false, true, true), 1.0 / 60);
  EXPECT_DOUBLE_EQ(ui::frame_period(false, false, false, true), 1.0 / 8);
  EXPECT_DOUBLE_EQ(ui::frame_period(true, true, false, true), 1.0 / 4);
}

// Calm is training with nobody acting for a second: watching alone is never
// calm, and any mouse motion ends it at once.
TEST(App, TheAppIsCalmOnlyWhileTrainingRunsAndNobodyActs) {
  Live h(small_training(), fresh_run_dir("app_calm"));
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  while (std::chrono::steady_clock::now() < end) h.frame(ImVec2(-10, -10), false);
  EXPECT_FALSE(h.app->calm()) << "watching, not training";
  h.session.command([](PendingCommands& p) { p.start_training = Algo::Homogeneous; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Training; }, 30));
  // The mouse still: calm within a second and a half (a deadline, not a sleep).
  const auto calm_by = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  while (!h.app->calm() && std::chrono::steady_clock::now() < calm_by)
    h.frame(ImVec2(-10, -10), false);
  EXPECT_TRUE(h.app->calm());
  const auto moved = std::chrono::steady_clock::now();  // (before the frame that sees it)
  h.frame(ImVec2(300, 300), false);                     // a motion
  EXPECT_FALSE(h.app->calm());
  // Calm again once a second has passed with the mouse still, not before.
  const auto again_by = moved + std::chrono::seconds(3);
  while (!h.app->calm() && std::chrono::steady_clock::now() < again_by)
    h.frame(ImVec2(300, 300), false);
  ASSERT_TRUE(h.app->calm());
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - moved).count(),
            ui::App::kCalmAfter);
  h.session.command([](PendingCommands& p) { p.stop = true; });
}

// While calm, the value map shown follows the live episode once a second,
// not four times: each 64 × 64 map costs the learner thread tens of
// milliseconds. A person moving the mouse gets the full rate back.
TEST(App, WhileCalmTheValueMapFollowsTheEpisodeOnceASecond) {
  ui::AppOptions a;
  a.overlay = MapKind::DeltaQ;
  Live h(small_training(), fresh_run_dir("app_calm_map"), a);
  h.session.command([](PendingCommands& p) { p.start_training = Algo::Homogeneous; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Training; }, 30));
  // The maps the session computes over `seconds` of frames (a new map: a new
  // model or pose in the snapshot's), and the shortest time between two of
  // them; `until_gap` ends the frames early once two come that close.
  struct Maps {
    int count = 0;
    double shortest_gap = 1e9;
  };
  auto maps_over = [&](double seconds, bool moving, double until_gap) {
    Maps m;
    int frame = 0;
    std::optional<std::pair<uint64_t, ValueMapRequest>> last;
    std::optional<std::chrono::steady_clock::time_point> last_at;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end && m.shortest_gap >= until_gap) {
      const float x = moving ? float(300 + 20 * (++frame % 2)) : -10.f;
      h.frame(ImVec2(x, moving ? 300.f : -10.f), false);
      const auto s = h.session.snapshot();
      if (!s->value_map) continue;
      const auto now = std::make_pair(s->value_map->model, s->value_map->request);
      if (!last || last->first != now.first || !(last->second == now.second)) {
        ++m.count;
        const auto t = std::chrono::steady_clock::now();
        if (last_at)
          m.shortest_gap =
              std::min(m.shortest_gap, std::chrono::duration<double>(t - *last_at).count());
        last_at = t;
      }
      last = now;
    }
    return m;
  };
  const auto calm_by = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!h.app->calm() && std::chrono::steady_clock::now() < calm_by)
    h.frame(ImVec2(-10, -10), false);
  ASSERT_TRUE(h.app->calm());
  const Maps calm = maps_over(3.2, false, 0);
  EXPECT_TRUE(h.app->calm());
  // Calm over 3.2 s: the map shown when it began, perhaps one asked for just
  // before, then one a second: at most 5 seen. (Without the rule: about 13.)
  EXPECT_GE(calm.count, 2);
  EXPECT_LE(calm.count, 5);
  // Acting: two maps within 0.6 s of each other (the session's own limit is
  // 4 a second), within 10 s however loaded the machine.
  const Maps acting = maps_over(10, true, 0.6);
  EXPECT_FALSE(h.app->calm());
  EXPECT_LT(acting.shortest_gap, 0.6) << acting.count << " maps; calm: " << calm.count;
  h.session.command([](PendingCommands& p) { p.stop = true; });
}

// The UI's own message is about what the user did last: it clears once they
// move on to another tab or edit the placement it spoke of (it stayed through
// tab switches, scrubbing and drags).
TEST(App, TheStatusBoxClearsWhenTheContextChanges) {
  Live h;
  const ImVec2 away(-10, -10);
  h.click("tab Placement");
  h.click("case 3");
  ASSERT_NE(h.app->message().find("case 3 placed"), std::string::npos) << h.app->message();
  h.frame(away, false);
  h.frame(away, false);
  EXPECT_NE(h.app->message().find("case 3 placed"), std::string::npos)
      << "kept while nothing changes";
  h.click("tab Replay");
  h.frame(away, false);
  EXPECT_EQ(h.app->message(), "") << "a tab switch";
  // Again, then the placement edited (as a drag or the command line does).
  h.click("tab Placement");
  h.click("case 3");
  ASSERT_NE(h.app->message().find("case 3 placed"), std::string::npos);
  h.frame(away, false);
  h.app->enter_placement(perpendicular_start(0, 1, 0));
  h.frame(away, false);
  EXPECT_EQ(h.app->message(), "") << "the placement edited";
}

// The Runs overlay averages what it shows (it sampled ~120 single episodes,
// then smoothed the samples: ΔQ of the homogeneous model read 16-18.5 where
// the centred 145-episode mean is 8.7-10.7). Each point against the shipped
// run's progress.csv, computed here directly.
TEST(App, TheRunsOverlayIsTheCentredMeanOfProgressCsvAtEachPoint) {
  ui::LoadedRun run;
  run.runs.push_back(
      read_progress(std::string(RODCARRY_SOURCE_DIR) + "/assets/models/homogeneous/progress.csv"));
  const auto& rows = run.runs[0];
  ASSERT_GT(rows.size(), 10000u);
  const std::vector<float> dq = ui::run_curve(rows, HistoryField::DeltaQ);
  auto mean = [&](size_t a, size_t b) {
    double sum = 0;
    int n = 0;
    for (size_t i = a; i < b; ++i)
      if (std::isfinite(dq[i])) sum += dq[i], ++n;
    return sum / n;
  };
  auto row_at = [&](float x) {  // the last episode ended by interaction x
    size_t i = 0;
    while (i + 1 < rows.size() && double(rows[i + 1].step) <= double(x)) ++i;
    return i;
  };
  const ui::Series smooth =
      ui::run_overlay_series(run, HistoryField::DeltaQ, ui::XAxis::Interactions, 145, 120);
  ASSERT_EQ(smooth.y.size(), 120u);
  for (size_t k : {size_t(30), size_t(90), size_t(119)}) {
    const size_t i = row_at(smooth.x[k]);
    const double want = mean(i >= 72 ? i - 72 : 0, std::min(rows.size(), i + 73));
    EXPECT_NEAR(smooth.y[k], want, 1e-4 * std::abs(want)) << "point " << k;
  }
  // Unsmoothed: each point the mean of the episodes since the one before.
  const ui::Series bins =
      ui::run_overlay_series(run, HistoryField::DeltaQ, ui::XAxis::Interactions, 0, 120);
  ASSERT_EQ(bins.y.size(), 120u);
  for (size_t k : {size_t(30), size_t(90)}) {
    const size_t a = row_at(bins.x[k - 1]) + 1, b = row_at(bins.x[k]) + 1;
    EXPECT_NEAR(bins.y[k], mean(a, b), 1e-4 * std::abs(mean(a, b))) << "point " << k;
  }
  // Against minutes of training: x is progress.csv's wall_time in minutes,
  // each point the mean of the episodes that ended since the one before.
  const ui::Series minutes =
      ui::run_overlay_series(run, HistoryField::DeltaQ, ui::XAxis::Minutes, 0, 120);
  ASSERT_EQ(minutes.y.size(), 120u);
  EXPECT_NEAR(minutes.x.back(), rows.back().wall_time / 60, 1e-3);
  auto row_by = [&](float minute) {  // the rows ended by then
    size_t n = 0;
    while (n < rows.size() && rows[n].wall_time / 60 <= double(minute)) ++n;
    return n;
  };
  for (size_t k : {size_t(30), size_t(90)}) {
    const size_t a = row_by(minutes.x[k - 1]), b = row_by(minutes.x[k]);
    ASSERT_GT(b, a);
    EXPECT_NEAR(minutes.y[k], mean(a, b), 1e-4 * std::abs(mean(a, b))) << "point " << k;
  }
  // The hover text reads each curve's value at its point nearest the mouse.
  ui::Series named = minutes;
  named.label = "homogeneous";
  char want[96];
  std::snprintf(want, sizeof want, "%.1f min\nhomogeneous: %.4g", double(minutes.x[30]),
                double(minutes.y[30]));
  EXPECT_EQ(ui::curve_values_text({named}, minutes.x[30] + 0.1f * (minutes.x[31] - minutes.x[30]),
                                  ui::XAxis::Minutes),
            want);
}

// The live training curve past one point per pixel column: each column's
// mean as the line and its min and max as the band. Two members' episodes
// interleaved (R̄_m 0 and 10 in turn) read 5 with a 0-10 band; the line drew
// each column's min then max, a zig-zag between the members.
TEST(App, TheLiveCurveAveragesEachColumnAndBandsItsRange) {
  History h;
  for (int i = 0; i < 20000; ++i) {
    HistoryPoint p;
    p.step = 160 * (i / 2 + 1);
    p.avg_return = i % 2 ? 10.f : 0.f;
    h.push(p);
  }
  const ui::Series s =
      ui::history_series(h, HistoryField::AvgReturn, 400, ui::XAxis::Interactions, 0);
  ASSERT_GE(s.y.size(), 300u);
  ASSERT_LE(s.y.size(), 400u);
  ASSERT_EQ(s.lo.size(), s.y.size());
  for (size_t k = 0; k < s.y.size(); ++k) {
    EXPECT_NEAR(s.y[k], 5.f, 0.5f) << k;  // a column of an even count of episodes: 5 exactly
    EXPECT_EQ(s.lo[k], 0.f);
    EXPECT_EQ(s.hi[k], 10.f);
    if (k) {
      EXPECT_GT(s.x[k], s.x[k - 1]);  // one point per column, left to right
    }
  }
  const ui::Series smooth =
      ui::history_series(h, HistoryField::AvgReturn, 400, ui::XAxis::Interactions, 50);
  EXPECT_TRUE(smooth.lo.empty());
  for (float y : smooth.y) EXPECT_NEAR(y, 5.f, 0.5f);
}

// The episode plots under the mouse: the step's values as text, and in a
// replay a click seeks to that step.
TEST(App, HoveringTheQPlotShowsTheValuesAndAClickSeeksTheReplay) {
  ui::Series a, b, band;
  a.label = "robot 1 max Q", a.y = {1.f, 2.5f, 3.f};
  b.label = "robot 2 max Q", b.y = {4.f, 5.f, 6.f};
  band.label = "driven by hand";
  ui::Series dq;
  dq.label = "running ΔQ", dq.y = {0.5f, 0.25f, NAN};
  EXPECT_EQ(ui::episode_values_text({a, b, band}, {dq}, 1),
            "step 1\nrobot 1 max Q: 2.5\nrobot 2 max Q: 5\nrunning ΔQ: 0.25");
  EXPECT_EQ(ui::episode_values_text({a, b}, {dq}, 2), "step 2\nrobot 1 max Q: 3\nrobot 2 max Q: 6");

  Live h;
  const auto ep = h.finished_episode();
  ASSERT_TRUE(ep);
  h.app->select_replay(ep->id);
  h.click("tab Replay");
  h.frame(ImVec2(-10, -10), false);
  const ui::PlotLayout& l = h.app->episode_plot();
  const int n = int(ep->max_q.size());
  ASSERT_GT(n, 40);
  const int want = n / 2;
  const float x = l.area_min.x + (l.area_max.x - l.area_min.x) * float(want) / float(n - 1);
  const ImVec2 at(x, 0.5f * (l.area_min.y + l.area_max.y));
  h.frame(at, false);
  h.frame(at, true);
  h.frame(at, false);
  EXPECT_NEAR(h.app->replay_step(), want, 1);
  EXPECT_FALSE(h.app->replay_playing());
}

// F shows the whole room; F again follows the robots, large enough to grab.
TEST(App, FShowsTheWholeRoomAndFAgainFollows) {
  Live h;
  auto press = [&] {
    h.renderer.io().KeysDown[int('F')] = true;
    h.frame(ImVec2(-10, -10), false);
    h.renderer.io().KeysDown[int('F')] = false;
    h.frame(ImVec2(-10, -10), false);
  };
  const float radius = float(h.config.task.robot_radius);
  ASSERT_TRUE(h.app->following());
  EXPECT_GE(2 * radius * h.app->scene_transform().scale, 24.f);
  press();
  EXPECT_FALSE(h.app->following());
  EXPECT_LT(2 * radius * h.app->scene_transform().scale, 20.f) << "the whole room";
  press();
  EXPECT_TRUE(h.app->following());
  EXPECT_GE(2 * radius * h.app->scene_transform().scale, 24.f);
  // Once the camera is the user's (a wheel zoom), F gives the whole room first.
  h.renderer.io().MouseWheel = 1;
  const auto& scene = h.app->widget_rects().at("caption");
  h.renderer.io().MousePos = ImVec2(scene.min.x + 200, scene.min.y - 100);
  h.renderer.render([&] { h.app->frame(); });
  EXPECT_FALSE(h.app->following());
  press();
  EXPECT_FALSE(h.app->following());
  EXPECT_LT(2 * radius * h.app->scene_transform().scale, 20.f);
}

// Ctrl + and Ctrl − step the UI scale (and Ctrl 0 goes back to 100 %), so a
// scale whose toolbar is off screen can be undone from the keyboard.
TEST(App, CtrlPlusAndMinusStepTheUiScale) {
  Live h;
  auto press = [&](int key) {
    ImGuiIO& io = h.renderer.io();
    io.KeyCtrl = true;
    io.KeysDown[key] = true;
    h.frame(ImVec2(-10, -10), false);
    io.KeysDown[key] = false;
    h.frame(ImVec2(-10, -10), false);
    io.KeyCtrl = false;
  };
  ASSERT_EQ(h.app->ui_scale(), 0);
  press('=');
  EXPECT_EQ(h.app->ui_scale(), 1);
  press(334);  // the keypad's +
  EXPECT_EQ(h.app->ui_scale(), 2);
  for (int i = 0; i < 3; ++i) press('=');
  EXPECT_EQ(h.app->ui_scale(), ui::kUiScaleCount - 1);  // no further
  press('-');
  EXPECT_EQ(h.app->ui_scale(), ui::kUiScaleCount - 2);
  press('0');
  EXPECT_EQ(h.app->ui_scale(), 0);
  press(333);  // the keypad's −: not below 100 %
  EXPECT_EQ(h.app->ui_scale(), 0);
}

// The first window follows the UI scale (1280 × 800 at 100 %), within the
// screen's work area; a size given is kept.
TEST(Window, TheFirstWindowGrowsWithTheUiScaleWithinTheWorkArea) {
  int w = 0, h = 0;
  ui::fit_window(w, h, 1920, 1080, 1.f);
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 800);
  w = h = 0;
  ui::fit_window(w, h, 1920, 1080, 1.5f);  // 1920 × 1200 wanted: the work area's limits
  EXPECT_EQ(w, 1920 - 16);
  EXPECT_EQ(h, 1080 - 48);
  w = h = 0;
  ui::fit_window(w, h, 3840, 2160, 2.f);
  EXPECT_EQ(w, 2560);
  EXPECT_EQ(h, 1600);
  w = 1300, h = 760;
  ui::fit_window(w, h, 1920, 1080, 2.f);
  EXPECT_EQ(w, 1300);
  EXPECT_EQ(h, 760);
}

// At 100, 150 and 200 % in a 1280×720 and a 1280×800 window every toolbar
// item is on screen, inside the scene's panel, and none covers another.
TEST(App, TheToolbarStaysOnScreenAtEveryScale) {
  const char* items[] = {"overlay",    "follow", "fit",   "record",
                         "screenshot", "scale",  "wheel", "wheel hold"};
  for (const ImVec2 size : {ImVec2(1280, 720), ImVec2(1280, 800)}) {
    for (const int scale : {0, 2, 3}) {
      Config config;
      Session session(config, SessionOptions{});
      ui::OffscreenRenderer renderer(int(size.x), int(size.y));
      ui::AppOptions options;
      options.ui_scale = scale;
      ui::App app(session, config, options);
      for (int i = 0; i < 3; ++i) renderer.render([&] { app.frame(); });
      const float panel_right =
          size.x - std::floor(std::max(400.f * ui::kUiScales[scale], 0.31f * size.x));
      std::vector<ui::WidgetRect> seen;
      for (const char* name : items) {
        SCOPED_TRACE(std::string(name) + " at " + std::to_string(ui::kUiScales[scale]) + " in " +
                     std::to_string(int(size.x)) + "x" + std::to_string(int(size.y)));
        const auto& rects = app.widget_rects();
        ASSERT_TRUE(rects.count(name));
        const auto& r = rects.at(name);
        EXPECT_GE(r.min.x, 0);
        EXPECT_GE(r.min.y, 0);
        EXPECT_LE(r.max.x, panel_right);
        EXPECT_LE(r.max.y, size.y * 0.56f);
        for (const auto& o : seen)
          EXPECT_FALSE(r.min.x < o.max.x && o.min.x < r.max.x && r.min.y < o.max.y &&
                       o.min.y < r.max.y);
        seen.push_back(r);
      }
    }
  }
}

// The exit line's label, where drawn, is whole inside the scene and clear of
// the caption, also where the follow view cuts the line or a two-line
// caption reaches down to it.
TEST(App, TheExitLineLabelIsWholeAndClearOfTheCaption) {
  int drawn = 0;
  for (const int scale : {0, 2, 3}) {
    Config config;
    Session session(config, SessionOptions{});
    ui::OffscreenRenderer renderer(1280, 800);
    ui::AppOptions options;
    options.ui_scale = scale;
    ui::App app(session, config, options);
    for (const InitialCondition& ic :
         {perpendicular_start(0, -3.5, 0.0), perpendicular_start(3.5, -3.8, 1.5),
          perpendicular_start(-3.5, -3.8, 1.5)}) {
      app.enter_placement(ic);
      for (int i = 0; i < 3; ++i) renderer.render([&] { app.frame(); });
      const auto& r = app.widget_rects();
      if (!r.count("exit line")) continue;
      ++drawn;
      const auto& label = r.at("exit line");
      const auto& cap = r.at("caption");
      const auto& scene = r.at("overlay");  // the toolbar's first item: the scene's left edge
      SCOPED_TRACE("scale " + std::to_string(ui::kUiScales[scale]));
      EXPECT_GE(label.min.x, scene.min.x - 10);
      EXPECT_LE(label.max.x, r.at("plots").max.x) << "inside the window's left panels";
      const bool apart = label.max.x <= cap.min.x || cap.max.x <= label.min.x ||
                         label.max.y <= cap.min.y || cap.max.y <= label.min.y;
      EXPECT_TRUE(apart) << "over the caption";
    }
  }
  EXPECT_GE(drawn, 3) << "drawn at all";
  // At 200 %, a replay near the end of a successful episode: the robots in
  // the doorway, the line's east end out of the follow view.
  ui::AppOptions big;
  big.ui_scale = 3;
  Live h(Config{}, SessionOptions{}, big);
  const auto ep = h.finished_episode();
  ASSERT_NE(ep, nullptr);
  ASSERT_EQ(ep->outcome, Outcome::Success);
  h.app->select_replay(ep->id);
  int seen = 0, cut = 0;
  for (int back : {4, 8, 12, 16}) {
    h.app->seek_replay(int(ep->frames.size()) - back);
    h.frame(ImVec2(-10, -10), false);
    h.frame(ImVec2(-10, -10), false);
    const auto& r = h.app->widget_rects();
    if (!r.count("exit line")) continue;
    ++seen;
    const double o = h.config.task.room_half_size + h.config.task.wall_thickness;
    cut += h.app->scene_transform().to_screen(o, 0).x > r.at("plots").max.x;
    const auto& label = r.at("exit line");
    const auto& cap = r.at("caption");
    EXPECT_LE(label.max.x, r.at("plots").max.x) << back << " steps before the end";
    EXPECT_TRUE(label.max.y <= cap.min.y || label.max.x <= cap.min.x || cap.max.x <= label.min.x);
  }
  EXPECT_GE(seen, 1);
  EXPECT_GE(cut, 1) << "the line's east end out of view at least once";
}

// At a scale too large for the window, the plots show one at a time, each
// with room for its data; side by side at 100 %.
TEST(App, EveryPlotKeepsRoomForItsDataAtEveryScale) {
  for (const ImVec2 size : {ImVec2(1280, 720), ImVec2(1280, 800)}) {
    for (const int scale : {0, 2, 3}) {
      SCOPED_TRACE(std::to_string(ui::kUiScales[scale]) + " in " + std::to_string(int(size.x)) +
                   "x" + std::to_string(int(size.y)));
      ui::AppOptions options;
      options.ui_scale = scale;
      Live h(Config{}, SessionOptions{}, options, size);
      const ui::App& app = *h.app;
      for (int i = 0; i < 3; ++i) h.frame(ImVec2(-10, -10), false);
      const auto& plots = app.widget_rects().at("plots");
      auto tall = [](const ui::PlotLayout& l) { return l.area_max.y - l.area_min.y; };
      auto inside = [&](const ui::PlotLayout& l) {
        for (const auto& t : l.texts)
          EXPECT_LE(t.max.x, plots.max.x + 0.5f) << t.text << " past the panel";
      };
      const bool compact = app.widget_rects().count("plots Q") > 0;
      EXPECT_EQ(compact, scale != 0) << "one at a time only where two do not fit";
      if (!compact) {
        EXPECT_GE(tall(app.episode_plot()), 100.f);
        EXPECT_GE(tall(app.delta_q_plot()), 50.f);
        EXPECT_GE(tall(app.curves_plot()), 100.f);
        continue;
      }
      const float want = 0.3f * (plots.max.y - plots.min.y);
      EXPECT_GE(tall(app.episode_plot()), want);
      inside(app.episode_plot());
      h.click("plots ΔQ");
      EXPECT_GE(tall(app.delta_q_plot()), want);
      inside(app.delta_q_plot());
      h.click("plots curves");
      EXPECT_GE(tall(app.curves_plot()), 50.f);  // under its options' rows
      inside(app.curves_plot());
      // Every option on screen, in the panel, and none over another.
      std::vector<ui::WidgetRect> seen;
      for (const char* name :
           {"plots Q", "plots ΔQ", "plots curves", "plot tab", "curve", "x axis", "smoothing"}) {
        ASSERT_TRUE(app.widget_rects().count(name)) << name;
        const auto& r = app.widget_rects().at(name);
        EXPECT_GE(r.min.x, plots.min.x - 0.5f) << name;
        EXPECT_LE(r.max.x, plots.max.x + 0.5f) << name;
        EXPECT_LE(r.max.y, app.curves_plot().area_min.y) << name;
        for (const auto& o : seen)
          EXPECT_FALSE(r.min.x < o.max.x && o.min.x < r.max.x && r.min.y < o.max.y &&
                       o.min.y < r.max.y)
              << name;
        seen.push_back(r);
      }
    }
  }
}

// Every watched episode that fails stays in the failures list after the
// recent list has moved on; a pinned one stays when the session has let it go,
// and a branch runs from it, beside it.
TEST(App, FailuresAreKeptAPinnedOneOutlivesThemAndBranchesBesideIt) {
  Config c;
  c.task.horizon = 30;  // every watched episode runs out of time: a failure
  SessionOptions o;
  o.keep_failures = 12;
  ui::AppOptions a;
  const std::string presets = scratch::path("app_failures.toml");
  a.user_presets = presets;
  Live h(c, o, a);
  h.session.command([](PendingCommands& p) { p.speed = 0; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.failures.size() >= 12; }, 60));
  h.session.command([](PendingCommands& p) { p.pause = true; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Paused; }, 10));
  const auto snap = h.session.snapshot();
  EXPECT_EQ(snap->recorded.size(), 8u);
  ASSERT_EQ(snap->failures.size(), 12u);
  for (const auto& f : snap->failures) EXPECT_EQ(f->outcome, Outcome::Timeout);
  const auto oldest = snap->failures.front();
  EXPECT_LT(oldest->id, snap->recorded.front()->id) << "older than the whole recent list";
  // The failures list shows it; a click on its row replays it.
  h.click("tab Replay");
  h.click("replay failures");
  h.frame(ImVec2(-10, -10), false);
  // Their starts, saved as presets, load again: one per failure, in order.
  h.click("replay save starts");
  const auto saved = load_presets(presets, h.config.task);
  ASSERT_EQ(saved.size(), 12u) << h.app->message();
  for (size_t i = 0; i < saved.size(); ++i) {
    EXPECT_EQ(saved[i].start, snap->failures[i]->tape.start);
    EXPECT_EQ(saved[i].name, "#" + std::to_string(snap->failures[i]->id) + " timeout");
  }
  // Saved again: nothing added, and the status says why.
  h.click("replay save starts");
  EXPECT_EQ(load_presets(presets, h.config.task).size(), 12u);
  EXPECT_NE(h.app->message().find("added 0 presets to " + presets +
                                  " (12 in the file; 12 already there)"),
            std::string::npos)
      << h.app->message();
  h.app->select_replay(oldest->id);
  h.frame(ImVec2(-10, -10), false);
  ASSERT_EQ(h.app->replayed_record(), oldest->id);
  h.click("replay pin");
  h.click("replay pinned");
  h.click("replay newest row");
  EXPECT_EQ(h.app->replayed_record(), oldest->id) << "the pinned list's one row";
  // More failures push it out of the session's lists; pinned, it stays.
  h.session.command([](PendingCommands& p) { p.resume = true; });
  ASSERT_TRUE(h.wait(
      [&](const Snapshot& s) { return !s.failures.empty() && s.failures.front()->id > oldest->id; },
      60));
  h.session.command([](PendingCommands& p) { p.pause = true; });
  h.click("replay live");
  h.click("replay newest row");
  ASSERT_EQ(h.app->replayed_record(), oldest->id);
  // Branch at step 10: the branch runs from the pinned record, drawn beside it.
  for (int i = 0; i < 10; ++i) {
    h.renderer.io().KeysDown[ImGui::GetKeyIndex(ImGuiKey_RightArrow)] = true;
    h.frame(ImVec2(-10, -10), false);
    h.renderer.io().KeysDown[ImGui::GetKeyIndex(ImGuiKey_RightArrow)] = false;
    h.frame(ImVec2(-10, -10), false);
  }
  ASSERT_EQ(h.app->replay_step(), 10);
  h.click("branch");
  ASSERT_TRUE(h.wait(
      [&](const Snapshot& s) {
        return std::any_of(s.recorded.begin(), s.recorded.end(),
                           [&](const auto& r) { return r->branch_of == oldest->id; });
      },
      30))
      << h.session.snapshot()->status;
}

// "Edit the placement first", then Branch here and Run: a branch from the
// edited pose at rest, named so, beside its original.
TEST(App, ABranchFromAnEditedPlacementIsABranchAtRestBesideItsOriginal) {
  Live h;
  const auto ep = h.finished_episode();
  ASSERT_NE(ep, nullptr);
  h.click("tab Replay");
  h.app->select_replay(ep->id);
  h.app->seek_replay(40);
  h.frame(ImVec2(-10, -10), false);
  h.click("edit branch");
  h.click("branch");
  h.frame(ImVec2(-10, -10), false);  // the Placement tab, drawn
  ASSERT_TRUE(h.app->placing());
  EXPECT_NE(h.app->message().find("at rest (velocities zero)"), std::string::npos)
      << h.app->message();
  h.click("fit");  // the whole room, where the original began
  h.session.command([](PendingCommands& p) { p.speed = 0.25; });
  h.click("run from here");
  // While it runs: a branch from its first step, drawn beside its original,
  // and the caption says so.
  ASSERT_TRUE(h.wait(
      [&](const Snapshot& s) {
        return s.live.branch_of == ep->id && s.live.frames.size() >= 2 &&
               s.live.outcome == Outcome::Running;
      },
      30))
      << h.session.snapshot()->status;
  h.session.command([](PendingCommands& p) { p.pause = true; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.activity == Activity::Paused; }, 10));
  const auto running = h.session.snapshot();
  EXPECT_TRUE(running->live.branch_edited);
  EXPECT_EQ(running->live.branch_step, 40);
  const auto& img = h.frame(ImVec2(-10, -10), false);
  EXPECT_EQ(h.app->scene_caption().rfind("branch of #" + std::to_string(ep->id) +
                                             " at step 40, from the edited placement · paused",
                                         0),
            0u)
      << h.app->scene_caption();
  // The original's first steps, dashed (steps 1 and 2 of every 6 drawn), far
  // from where the branch's robots are now: drawn in robot 1's colour.
  const ui::SceneTransform tf = h.app->scene_transform();
  const float radius = float(h.config.task.robot_radius) * tf.scale;
  int sampled = 0, drawn = 0;
  for (size_t k = 1; k < 30; ++k) {
    if ((k / 3) % 2) continue;
    const Pose2& p = ep->frames[k].robots[0];
    const ImVec2 at = tf.to_screen(p.x, p.y);
    bool clear = true;
    for (const Pose2& r : running->live.frames.back().robots)
      clear = clear && std::hypot(at.x - tf.to_screen(r.x, r.y).x,
                                  at.y - tf.to_screen(r.x, r.y).y) > radius + 6;
    if (!clear) continue;
    ++sampled;
    drawn += !near_colour(pixel(img, at), ui::colors::kFloor, 12);
  }
  ASSERT_GE(sampled, 4);
  EXPECT_GE(4 * drawn, 3 * sampled) << drawn << " of " << sampled;  // (line ends anti-aliased)
  h.session.command([](PendingCommands& p) {
    p.resume = true;
    p.speed = 0;
  });
  ASSERT_TRUE(
      h.wait([&](const Snapshot& s) { return recorded_branch_of(s, ep->id) != nullptr; }, 30))
      << h.session.snapshot()->status;
  const auto b = recorded_branch_of(*h.session.snapshot(), ep->id);
  EXPECT_EQ(b->start, "branch of #" + std::to_string(ep->id) + " at step 40 (edited start)");
  EXPECT_EQ(b->branch_step, 40);
  EXPECT_TRUE(b->branch_edited);
  // Its first frame is the replayed step's pose.
  EXPECT_NEAR(b->frames.front().rod.x, ep->frames[40].rod.x, 1e-6);
  EXPECT_NEAR(b->frames.front().rod.y, ep->frames[40].rod.y, 1e-6);
  // Its Q curves begin at the original's step 40: gaps before, its own values
  // after; both plots span the longer of the two.
  const ui::EpisodeCurves c = ui::episode_curves(b.get(), ep.get());
  ASSERT_EQ(c.offset, 40);
  ASSERT_EQ(c.q.size(), 4u);  // the original's two dashed lines, then the branch's two
  EXPECT_EQ(c.q[0].label, "original, robot 1");
  EXPECT_EQ(c.q[2].label, "robot 1 max Q");
  ASSERT_EQ(c.q[2].y.size(), 40 + b->max_q.size());
  for (size_t k = 0; k < 40; ++k) EXPECT_TRUE(std::isnan(c.q[2].y[k])) << k;
  for (size_t j = 0; j < b->max_q.size(); ++j) {
    EXPECT_EQ(c.q[2].y[40 + j], b->max_q[j][0]);
    EXPECT_EQ(c.q[3].y[40 + j], b->max_q[j][1]);
  }
  EXPECT_EQ(c.steps, std::max(ep->max_q.size(), 40 + b->max_q.size()));
  ASSERT_EQ(c.dq.size(), 2u);
  for (const auto& line : c.dq) EXPECT_EQ(line.y.size(), c.steps);
  EXPECT_FLOAT_EQ(c.dq[0].y[40], std::abs(b->max_q[0][0] - b->max_q[0][1]));
  // A plain branch lines up as it is.
  EpisodeRecord plain = *b;
  plain.branch_edited = false;
  EXPECT_EQ(ui::episode_curves(&plain, ep.get()).offset, 0);
}

// A branch's original is kept by the app: after the session has let it go
// (newer episodes pushed it out of every list), the replayed branch is still
// drawn beside it.
TEST(App, ABranchKeepsItsOriginalAfterTheSessionLetsItGo) {
  Live h;
  const auto ep = h.finished_episode();
  ASSERT_NE(ep, nullptr);
  h.click("tab Replay");
  h.app->select_replay(ep->id);
  h.app->seek_replay(20);
  h.frame(ImVec2(-10, -10), false);
  h.click("branch");
  ASSERT_TRUE(
      h.wait([&](const Snapshot& s) { return recorded_branch_of(s, ep->id) != nullptr; }, 30));
  const auto b = recorded_branch_of(*h.session.snapshot(), ep->id);
  h.app->select_replay(b->id);
  h.frame(ImVec2(-10, -10), false);
  ASSERT_EQ(h.app->replayed_record(), b->id);
  h.session.command([](PendingCommands& p) {
    p.new_episode = true;
    p.resume = true;
    p.speed = 0;
  });
  auto listed = [&](const Snapshot& s) {
    for (const auto* list : {&s.recorded, &s.failures})
      for (const auto& r : *list)
        if (r->id == ep->id) return true;
    return false;
  };
  ASSERT_TRUE(h.wait([&](const Snapshot& s) { return !listed(s) && s.recorded.size() >= 8; }, 60));
  h.frame(ImVec2(-10, -10), false);
  ASSERT_EQ(h.app->replayed_record(), b->id);
  bool original = false;
  for (const auto& t : h.app->episode_plot().texts)
    original = original || t.text == "original, robot 1";
  EXPECT_TRUE(original) << "the original's curve in the legend";
  // An edited branch's steps read against its original's too.
  EpisodeRecord edited = *b;
  edited.branch_edited = true;
  edited.branch_step = 49;
  EXPECT_EQ(ui::step_text(edited, 39), "step 39 (88 of #" + std::to_string(ep->id) + ")");
  EXPECT_EQ(ui::step_text(*b, 39), "step 39");
}

// Adding a placement to a presets file that is there but does not load
// leaves the file as it was and says why.
TEST(App, AddingToAPresetsFileThatDoesNotLoadLosesNothing) {
  ui::AppOptions a;
  const std::string path = scratch::path("app_presets_bad.toml");
  a.user_presets = path;
  const std::string text = "[[case]]\nname = \"mine\"\nx = 0.0\ny = oops\n";
  std::ofstream(path) << text;
  Live h(Config{}, SessionOptions{}, a);
  h.app->enter_placement(perpendicular_start(0, 1, 0));
  h.frame(ImVec2(-10, -10), false);
  h.frame(ImVec2(-10, -10), false);
  h.click("add preset");
  std::ifstream in(path);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, text);
  EXPECT_EQ(h.app->message().rfind("not saved: ", 0), 0u) << h.app->message();
}

// Recording what is watched as fast as the machine goes (the episode far
// faster than the frames, as under load): the episode waits for the video,
// and the video holds a frame for every step taken while it recorded.
TEST(App, ARecordingWhileWatchingHoldsEveryStepUnderLoad) {
  const std::string out = scratch::path("app_record_live");
  std::filesystem::create_directories(out);
  ui::AppOptions a;
  a.output_dir = out;
  Live h(Config{}, SessionOptions{}, a);
  h.session.command([](PendingCommands& p) { p.speed = 0; });
  ASSERT_TRUE(h.wait([](const Snapshot& s) { return s.watch_steps > 50; }, 30));
  h.click("record");
  // The first frame is taken once the gate holds, at the step it holds.
  uint64_t from = 0;
  for (int i = 0; i < 500 && !from; ++i) {
    const auto s = h.session.snapshot();
    h.frame(ImVec2(-10, -10), false);
    if (s->watch_gate && s->watch_steps <= s->watch_gate) from = s->watch_steps;
  }
  ASSERT_GT(from, 0u);
  for (int i = 0; i < 150; ++i) h.frame(ImVec2(-10, -10), false);
  const uint64_t to = h.session.snapshot()->watch_steps;
  h.click("record");  // Stop rec.: two more frames recorded, the third stops it
  h.frame(ImVec2(-10, -10), false);
  const auto s = h.session.snapshot();
  EXPECT_EQ(s->watch_gate, 0u) << "the gate lifts with the recording";
  const std::string& m = h.app->message();
  const size_t open = m.rfind('('), space = m.find(" frames)", open);
  ASSERT_TRUE(open != std::string::npos && space != std::string::npos) << m;
  const long frames = std::stol(m.substr(open + 1, space - open - 1));
  // A frame of each step from `from` to `to`, and of the (at most two)
  // steps of the stop click's frames: no step the video missed.
  EXPECT_GT(frames, 20) << m;
  EXPECT_GE(uint64_t(frames), to - from + 1) << "no step taken that the video missed: " << m;
  EXPECT_LE(uint64_t(frames), to - from + 3) << m;
  // Free again, it races on.
  ASSERT_TRUE(h.wait([&](const Snapshot& n) { return n.watch_steps > to + 2000; }, 30));
}
