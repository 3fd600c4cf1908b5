#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/sim/env.h"
#include "core/sim/error.h"
#include "core/sim/scripted.h"
#include "tests/scratch.h"
#include "tests/wall_drive.h"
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
  expect_near_colour(pixel(img, w, tf.to_screen(0, -5.5)), ui::colors::kFloor, 30,
                     "doorway is open floor");
  const Frame& end = trial.trajectory.back();
  // Just off the centre (the heading tick is white): solid robot colours at the end.
  const double dx = 0.12;
  expect_near_colour(pixel(img, w, tf.to_screen(end.robots[0].x + dx, end.robots[0].y + dx)),
                     ui::colors::kRobot1, 25, "robot 1 at the end");
  expect_near_colour(pixel(img, w, tf.to_screen(end.robots[1].x + dx, end.robots[1].y + dx)),
                     ui::colors::kRobot2, 25, "robot 2 at the end");
  // A pale robot-1 tint at the start: bluer than it is red.
  const ImU32 s = pixel(img, w,
                        tf.to_screen(trial.trajectory.front().robots[0].x + dx,
                                     trial.trajectory.front().robots[0].y - dx));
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
  const auto path = rodcarry::scratch::path("render_test.png");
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

TEST(Plot, TickLabelsOfOneAxisShareTheirUnit) {
  EXPECT_EQ(ui::tick_text(5000), "5000");
  EXPECT_EQ(ui::tick_text(35000), "35k");
  // On an axis to 35k, 5000 reads 5k; on one to 3 M, 500 k reads 0.5M.
  std::vector<std::string> labels;
  const auto ticks = ui::nice_ticks(0, 35000, 8);
  for (double v : ticks) labels.push_back(ui::tick_text(v, ticks.back()));
  ASSERT_GE(labels.size(), 3u);
  EXPECT_EQ(labels[0], "0");
  EXPECT_EQ(labels[1], "5k");
  for (const auto& l : labels) EXPECT_TRUE(l == "0" || l.back() == 'k') << l;
  EXPECT_EQ(ui::tick_text(500000, 3e6), "0.5M");
  EXPECT_EQ(ui::tick_text(0.25, 1), "0.25");
  EXPECT_EQ(ui::tick_text(-20, 60), "-20");
}

#include "core/learn/model_policy.h"
#include "core/learn/value_map.h"
#include "core/sim/evaluator.h"
#include "core/sim/presets.h"
#include "ui/value_map_view.h"

namespace {
std::string shipped(const std::string& algo) {
  return std::string(RODCARRY_SOURCE_DIR) + "/assets/models/" + algo;
}
bool close_to(ImU32 a, ImU32 b, int tol) {
  for (int s : {0, 8, 16})
    if (std::abs(int((a >> s) & 0xFF) - int((b >> s) & 0xFF)) > tol) return false;
  return true;
}
}  // namespace

TEST(Render, QCurvesOfASuccessfulEpisodeAreVisibleToTheirEnd) {
  // The legend sits outside the data area: in the last 10 % of the Q plot
  // both robots' curves are drawn in their colours (Q rises to about +400
  // there, where a legend inside the plot used to hide them).
  TaskConfig t;
  ModelPolicy policy(load_model(shipped("homogeneous")), t);
  const auto cases =
      load_presets(std::string(RODCARRY_SOURCE_DIR) + "/assets/presets/cases.toml", t);
  EvalOptions opt;
  opt.trials = 1;
  opt.threads = 1;
  opt.starts = {cases[2].start};
  opt.keep_trajectories = true;
  const TrialResult trial = evaluate(t, policy, opt).per_trial[0];
  ASSERT_EQ(trial.outcome, Outcome::Success);
  const int w = 1200, h = 1000;
  ui::OffscreenRenderer r(w, h);
  ui::PlotLayout layout;
  const auto& img = r.render([&] { layout = ui::draw_trajectory_figure(t, trial, "case 3"); });
  // Where each robot's curve passes in its last 10 %, the pixel is a curve's
  // colour (its own, or the other robot's where the two curves meet), never
  // the white of a background drawn over it.
  const size_t n = trial.q.size(), from = n - n / 10;
  ASSERT_GT(n, 100u);
  auto at = [&](size_t i, float v) {
    const float x = layout.area_min.x +
                    float(double(i) / double(n - 1)) * (layout.area_max.x - layout.area_min.x);
    const float y = layout.area_max.y - float((v - layout.y_min) / (layout.y_max - layout.y_min)) *
                                            (layout.area_max.y - layout.area_min.y);
    return ImVec2(x, y);
  };
  for (int robot = 0; robot < 2; ++robot) {
    int drawn = 0, total = 0;
    for (size_t i = from; i < n; ++i) {
      const ImVec2 c = at(i, trial.q[i][size_t(robot)]);
      bool curve = false;  // within a pixel of the point (the line is 1.8 px wide, anti-aliased)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          const ImU32 p = pixel(img, w, ImVec2(c.x + float(dx), c.y + float(dy)));
          curve =
              curve || close_to(p, ui::colors::kRobot1, 50) || close_to(p, ui::colors::kRobot2, 50);
        }
      ++total;
      drawn += curve;
    }
    EXPECT_GE(drawn, int(0.9 * total))
        << "robot " << robot + 1 << "'s curve is hidden in the last 10 %";
  }
  // And nothing of the plot's text is in the data area.
  for (const auto& box : layout.texts)
    EXPECT_FALSE(box.min.x < layout.area_max.x && box.max.x > layout.area_min.x &&
                 box.min.y < layout.area_max.y && box.max.y > layout.area_min.y)
        << "'" << box.text << "' is drawn over the data";
}

TEST(Plot, NoTwoTextsOfAPlotOverlap) {
  // The plot's own layout knows every text box it draws: title, hover
  // read-out, legend entries, tick labels of both axes, the x label.
  ui::OffscreenRenderer r(1400, 900);
  std::vector<ui::PlotLayout> layouts;
  std::vector<float> boxes_min_x, boxes_max_x;
  r.render([&] {
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    auto series = [](int n, float scale, bool right) {
      std::vector<ui::Series> s(3);
      const char* names[] = {"robot 1 max Q with a long legend entry", "robot 2 max Q",
                             "running ΔQ"};
      for (int k = 0; k < 3; ++k) {
        s[size_t(k)].label = names[k];
        s[size_t(k)].color = IM_COL32(40 * k, 100, 200, 255);
        for (int i = 0; i < n; ++i)
          s[size_t(k)].y.push_back(scale * std::sin(0.01f * float(i * (k + 1))) + float(k));
      }
      if (right) s[2].axis = 1;
      return s;
    };
    // The last is short, as the ΔQ plot is at a large UI scale: its y axis has room for few labels.
    const ImVec2 boxes[][2] = {{{0, 0}, {300, 170}},    {{310, 0}, {800, 300}},
                               {{0, 310}, {1390, 600}}, {{810, 0}, {1390, 300}},
                               {{0, 610}, {420, 890}},  {{430, 610}, {1390, 715}}};
    int k = 0;
    for (const auto& b : boxes) {
      ui::PlotOptions o;
      o.title = k == 4 ? "a title far too long for its plot: it says what the plot shows, and then "
                         "some more, and more"
                       : "a title that says what the plot shows, long enough to meet the read-out";
      o.x_label = k % 2 ? "interactions" : "step";
      o.x_scale = k == 2 ? 16000.f : 1.f;  // x ticks up to millions
      o.hover = 40;
      layouts.push_back(ui::draw_plot(
          dl, b[0], b[1], series(k == 2 ? 900 : 120, k == 3 ? 12000.f : 300.f, k % 2 == 1), o));
      boxes_min_x.push_back(b[0].x);
      boxes_max_x.push_back(b[1].x);
      ++k;
    }
  });
  for (size_t p = 0; p < layouts.size(); ++p) {
    const auto& t = layouts[p].texts;
    ASSERT_GT(t.size(), p == 5 ? 5u : 8u);
    for (const auto& x : t) {  // and none runs out of its plot's box
      EXPECT_GE(x.min.x, boxes_min_x[p] - 0.5f) << "plot " << p << ": '" << x.text << "'";
      EXPECT_LE(x.max.x, boxes_max_x[p] + 0.5f) << "plot " << p << ": '" << x.text << "'";
    }
    for (size_t i = 0; i < t.size(); ++i)
      for (size_t j = i + 1; j < t.size(); ++j) {
        const bool overlap = t[i].min.x < t[j].max.x && t[j].min.x < t[i].max.x &&
                             t[i].min.y < t[j].max.y && t[j].min.y < t[i].max.y;
        EXPECT_FALSE(overlap) << "plot " << p << ": '" << t[i].text << "' overlaps '" << t[j].text
                              << "'";
      }
  }
}

TEST(Plot, AShortPlotOfANarrowRangeKeepsAYLabel) {
  // A range narrower than any coarser step (2.55 to 2.95) on a short plot: the
  // ticks are thinned, never all dropped.
  ui::OffscreenRenderer r(1000, 300);
  ui::PlotLayout layout;
  r.render([&] {
    ui::Series s;
    s.label = "running ΔQ";
    for (int i = 0; i < 100; ++i) s.y.push_back(2.75f + 0.2f * std::sin(0.1f * float(i)));
    ui::PlotOptions o;
    o.title = "ΔQ";
    o.x_label = "step";
    layout = ui::draw_plot(ImGui::GetBackgroundDrawList(), ImVec2(0, 0), ImVec2(960, 105), {s}, o);
  });
  ASSERT_GT(layout.area_max.y - layout.area_min.y, 10.f) << "the plot has a data area";
  int left_labels = 0;
  for (const auto& t : layout.texts) left_labels += t.max.x <= layout.area_min.x + 0.5f ? 1 : 0;
  EXPECT_GE(left_labels, 1) << "the y axis has a label";
  for (size_t i = 0; i < layout.texts.size(); ++i)
    for (size_t j = i + 1; j < layout.texts.size(); ++j) {
      const auto &a = layout.texts[i], &b = layout.texts[j];
      EXPECT_FALSE(a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y)
          << "'" << a.text << "' overlaps '" << b.text << "'";
    }
}

TEST(Plot, APlotWithoutValuesShowsNoTicks) {
  // No values yet (a series of NaN, and none at all): the title, legend, x
  // label and the note of why are drawn, but no tick labels that would read
  // as data from 0 to 1.
  ui::OffscreenRenderer r(1000, 300);
  ui::PlotLayout empty, full;
  r.render([&] {
    ui::Series s;
    s.label = "success";
    s.y.assign(10, std::nanf(""));
    ui::PlotOptions o;
    o.title = "success: no training run yet";
    o.x_label = "interactions";
    o.empty_note = "No run yet:\nstart one.";
    empty = ui::draw_plot(ImGui::GetBackgroundDrawList(), ImVec2(0, 0), ImVec2(960, 280), {s}, o);
    s.y.assign(10, 0.5f);
    full = ui::draw_plot(ImGui::GetBackgroundDrawList(), ImVec2(0, 0), ImVec2(960, 280), {s}, o);
  });
  std::vector<std::string> texts;
  for (const auto& t : empty.texts) texts.push_back(t.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"success: no training run yet", "interactions",
                                             "No run yet:", "start one.", "success"}));
  EXPECT_GT(full.texts.size(), texts.size() + 4) << "with values, the ticks are labelled";
}

TEST(Plot, AnAxisOfWholeNumbersHasNoTicksBetweenThem) {
  // An episode two steps in: x runs from 0 to 2, which nice ticks would cut
  // into tenths; steps are whole, and so are its ticks.
  ui::OffscreenRenderer r(1000, 300);
  ui::PlotLayout whole, any;
  r.render([&] {
    ui::Series s;
    s.label = "max Q";
    s.y = {1.f, 2.f, 1.5f};
    ui::PlotOptions o;
    o.title = "Q";
    o.x_label = "step";
    any = ui::draw_plot(ImGui::GetBackgroundDrawList(), ImVec2(0, 0), ImVec2(960, 280), {s}, o);
    o.integer_x = true;
    whole = ui::draw_plot(ImGui::GetBackgroundDrawList(), ImVec2(0, 0), ImVec2(960, 280), {s}, o);
  });
  auto x_labels = [](const ui::PlotLayout& l) {
    std::vector<std::string> out;
    for (const auto& t : l.texts)
      if (t.min.y >= l.area_max.y && t.text != "step") out.push_back(t.text);
    return out;
  };
  EXPECT_EQ(x_labels(whole), (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_GT(x_labels(any).size(), 3u) << "without it, the ticks are finer";
}

TEST(Render, ValueMapColoursChangeAcrossTheRoomAndItsLegendShowsTheScale) {
  TaskConfig t;
  ModelPolicy policy(load_model(shipped("homogeneous")), t);
  ValueMapRequest req;
  req.kind = MapKind::Robot1;
  req.phi = kPi / 2, req.theta1 = kPi, req.theta2 = kPi;
  const ValueMap m = compute_value_map(policy, t, req);
  EXPECT_LT(m.vmin + 50, m.vmax) << "a trained model's values differ across the room";
  const int w = 1100, h = 1000;
  ui::OffscreenRenderer r(w, h);
  ImVec4 legend;
  ui::SceneTransform tf;
  const auto& img = r.render([&] {
    legend = ui::draw_value_map_figure(t, m, 0, 0, "map");
    tf = ui::fit_scene(t, ImVec2(10, ImGui::GetTextLineHeight() + 14),
                       ImVec2(float(w) - 10, float(h) - 6));
  });
  // Sample the floor away from the assembly (at the origin) and the walls.
  std::vector<ImU32> colours;
  for (double x : {-3.5, 3.5})
    for (double y : {-3.5, 0.0, 3.5}) colours.push_back(pixel(img, w, tf.to_screen(x, y)));
  int distinct = 0;
  for (size_t i = 0; i < colours.size(); ++i) {
    bool seen = false;
    for (size_t j = 0; j < i; ++j) seen = seen || close_to(colours[i], colours[j], 12);
    distinct += !seen;
  }
  EXPECT_GE(distinct, 3) << "the map's colours hardly change";
  // The legend's colour bar: the top is the high end of the scale, the bottom the low end.
  const float bar_x = legend.z - 12;
  const float lh = 17.5f;
  bool top = false, bottom = false;
  for (float y = legend.y; y < legend.w; y += 1) {
    const ImU32 p = pixel(img, w, ImVec2(bar_x, y));
    top = top || close_to(p, ui::map_colour(1.f, 255), 30);
    bottom = bottom || close_to(p, ui::map_colour(0.f, 255), 30);
  }
  EXPECT_TRUE(top && bottom) << "no colour scale in the legend";
  (void)lh;
}

TEST(Render, AGridOfManyStartsKeepsItsCellsLegible) {
  // The layout: 3 columns for the shipped 9 cases, about square beyond, and a
  // default size that keeps cells of 400 px; too many starts or too small a
  // --size are refused naming what fits.
  EXPECT_EQ(ui::grid_columns(9), 3);
  EXPECT_EQ(ui::grid_columns(10), 4);
  EXPECT_EQ(ui::grid_columns(63), 8);
  int w = 0, h = 0;
  ui::grid_default_size(9, false, "cases.toml", w, h);
  EXPECT_EQ(w, 1500);
  EXPECT_EQ(h, 1560);
  ui::grid_default_size(63, false, "f.toml", w, h);
  EXPECT_EQ(w, 10 + 8 * 400);
  EXPECT_GE(h, 8 * 430);
  EXPECT_LE(h, ui::kMaxImageSide);
  ui::grid_default_size(1000, false, "f.toml", w, h);  // shrunk to fit, still legible
  EXPECT_LE(std::max(w, h), ui::kMaxImageSide);
  EXPECT_GE((w - 10) / ui::grid_columns(1000), ui::kGridMinCell);
  try {
    ui::grid_default_size(2000, false, "f.toml", w, h);
    ADD_FAILURE() << "2000 starts accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.toml holds 2000 starts; a grid holds at most"),
              std::string::npos)
        << e.what();
  }
  try {
    ui::check_grid_size(63, 1500, 1560, "1500x1560", "f.toml");
    ADD_FAILURE() << "cells of 186 px accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "--size 1500x1560: 63 starts in 8 columns and 8 rows need at least 1930x1988"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(ui::check_grid_size(63, 1930, 1988, "1930x1988", "f.toml"));
  // Too many for any size: the count is refused, not a size that cannot be given.
  try {
    ui::check_grid_size(1123, 8192, 8192, "8192x8192", "f.toml");
    ADD_FAILURE() << "1123 starts accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.toml holds 1123 starts; a grid holds at most 1122"),
              std::string::npos)
        << e.what();
  }
  // Fewer than 7 starts keep the shipped figure's cells, in fewer rows.
  ui::grid_default_size(3, false, "f.toml", w, h);
  EXPECT_EQ(h, 1560 - 2 * 497);
  ui::grid_default_size(5, true, "f.toml", w, h);
  EXPECT_EQ(h, 1240 - 390);

  // Twelve real episodes with long labels, drawn at the default size: each
  // label wraps onto a third line inside its cell (not elided onto one), and
  // every room is drawn whole, under the same number of label lines, however
  // many lines a name holds.
  TaskConfig t;
  std::vector<TrialResult> trials(12);
  std::vector<ui::GridCell> cells;
  for (int i = 0; i < 12; ++i) {
    Env env(t);
    ScriptedController sc(t);
    env.reset(perpendicular_start(-2.0 + 0.4 * i, 1.0, 0));
    for (int s = 0; s < 20 && !env.done(); ++s) env.step(sc.act(env.state()));
    trials[size_t(i)].trajectory = env.trajectory();
    std::string name = std::to_string(i + 1) + ".";
    while (name.size() < 300) name += " a start named at length";
    // Cell 2's name also holds 40 lines: it is cut to the 5 lines a label shows.
    if (i == 1)
      for (int k = 0; k < 40; ++k) name += "\nline";
    cells.push_back({&trials[size_t(i)], name + "\nshort"});
  }
  ui::grid_default_size(12, false, "f.toml", w, h);
  ASSERT_EQ(w, 10 + 4 * 400);
  ui::OffscreenRenderer r(w, h);
  float lh = 0;
  const auto& img = r.render([&] {
    ui::draw_grid_figure(t, cells, 4, "grid");
    lh = ImGui::GetTextLineHeight();
  });
  const float top = 2 * lh + 20, cw = (float(w) - 10) / 4, ch = (float(h) - top - 4) / 3;
  for (int i = 0; i < 12; ++i) {
    const float x0 = 10 + float(i % 4) * cw, y0 = top + float(i / 4) * ch;
    int text_third_line = 0, text_past_cell = 0;
    for (int y = int(y0 + 2 * lh + 2); y < int(y0 + 3 * lh - 2); ++y) {
      for (int x = int(x0); x < int(x0 + cw - 12); ++x)
        if (((pixel(img, w, ImVec2(float(x), float(y))) >> 8) & 0xFF) < 120) ++text_third_line;
      for (int x = int(x0 + cw - 6); x < int(x0 + cw); ++x)
        if (((pixel(img, w, ImVec2(float(x), float(y))) >> 8) & 0xFF) < 120) ++text_past_cell;
    }
    EXPECT_GT(text_third_line, 20) << "cell " << i + 1 << ": the label's third line";
    EXPECT_EQ(text_past_cell, 0) << "cell " << i + 1 << ": text at the cell's right edge";
    // At most five label lines (cell 2's), then the room.
    const ui::SceneTransform tf =
        ui::fit_scene(t, ImVec2(x0, y0 + 5 * lh + 2), ImVec2(x0 + cw - 8, y0 + ch - 6));
    expect_near_colour(pixel(img, w, tf.to_screen(0, 5.5)), ui::colors::kWall, 2, "north wall");
    expect_near_colour(pixel(img, w, tf.to_screen(-3.0, -5.5)), ui::colors::kWall, 2, "south wall");
    expect_near_colour(pixel(img, w, tf.to_screen(3.5, 3.5)), ui::colors::kFloor, 40,
                       "the north-east of the room is floor");
  }
}

TEST(Render, AGridTitleKeepsItsCountAndAVideoItsStepCounter) {
  // A long --presets path at a small size: the title wraps onto two lines,
  // and when that is not enough the path loses its beginning, not the count.
  const std::string path =
      "a_rather_long_directory_name/and_another_level_below_it/my_hand_placed_starts.toml";
  const std::string title = "homogeneous policy on the 9 starts of " + path + ": 9 successes";
  ui::OffscreenRenderer r(740, 800);
  std::vector<std::string> wide, narrow, one, spaced, unmarked;
  // A path of many short words: only the path is shortened, never the policy's name.
  std::string spaced_path = "/home/maria/Documents";
  for (int i = 0; i < 30; ++i) spaced_path += "/my dir " + std::to_string(i);
  spaced_path += "/starts near the door.toml";
  const std::string spaced_title =
      "heterogeneous (an ensemble of 2) policy on the 9 starts of " + spaced_path + ": 7 successes";
  float narrow_width = 0, counter_x = 0, lh = 0;
  const std::vector<uint8_t> img = r.render([&] {  // a copy: the next render reuses the buffer
    wide = ui::grid_title_lines(title, 1480, 2);
    narrow_width = ImGui::CalcTextSize(path.c_str()).x * 0.7f;
    narrow = ui::grid_title_lines(title, narrow_width, 2, path);
    spaced = ui::grid_title_lines(spaced_title, 700, 2, spaced_path);
    unmarked = ui::grid_title_lines(title, narrow_width, 2);
    one = ui::grid_title_lines("short title", 700, 2);
    counter_x = 740 - 10 - ImGui::CalcTextSize("step 0000000").x;
    lh = ImGui::GetTextLineHeight();
    ui::draw_grid_frame(TaskConfig{}, {}, 3, 1234, "t");
  });
  ASSERT_EQ(wide.size(), 1u);
  EXPECT_EQ(wide[0], title);  // it fits: unchanged
  EXPECT_EQ(one, std::vector<std::string>{"short title"});
  ASSERT_EQ(narrow.size(), 2u);
  const std::string last = narrow.back();
  EXPECT_EQ(last.substr(last.size() - 13), ": 9 successes") << last;
  EXPECT_NE(last.find("…"), std::string::npos) << last;
  EXPECT_NE(last.find("my_hand_placed_starts.toml"), std::string::npos)
      << last;  // the file's name stays
  EXPECT_EQ(narrow[0], "homogeneous policy on the 9 starts of");
  ASSERT_EQ(spaced.size(), 2u);
  EXPECT_EQ(spaced[0].rfind("heterogeneous (an ensemble of 2) policy on the 9 starts of", 0), 0u)
      << spaced[0];
  EXPECT_NE(spaced[1].find("/starts near the door.toml: 7 successes"), std::string::npos)
      << spaced[1];
  // Without the path marked, the end is elided: the count is lost.
  EXPECT_EQ(unmarked.back().find("successes"), std::string::npos) << unmarked.back();
  // A video frame's counter is drawn by the frame, in its own place at the
  // top right; a still figure has none.
  auto counter_pixels = [&](const std::vector<uint8_t>& image) {
    int n = 0;
    for (int y = 6; y < int(6 + lh); ++y)
      for (int x = int(counter_x); x < 730; ++x)
        if (((pixel(image, 740, ImVec2(float(x), float(y))) >> 8) & 0xFF) < 120) ++n;
    return n;
  };
  EXPECT_GT(counter_pixels(img), 30) << "no step counter at the top right";
  const auto& still = r.render([&] { ui::draw_grid_frame(TaskConfig{}, {}, 3, -1, "t"); });
  EXPECT_EQ(counter_pixels(still), 0);
}

// The greedy-action map of either robot: the map holds the joint greedy
// action (4·a1 + a2) of each cell; robot 2's map is coloured by a2, robot
// 1's by a1, and the two differ somewhere in the room for a trained model.
TEST(Render, EachRobotHasAGreedyActionMap) {
  TaskConfig t;
  ModelPolicy policy(load_model(shipped("homogeneous")), t);
  ValueMapRequest req;
  req.phi = kPi / 2, req.theta1 = kPi, req.theta2 = kPi;
  req.kind = MapKind::Action;
  const ValueMap a1 = compute_value_map(policy, t, req);
  req.kind = MapKind::Action2;
  const ValueMap a2 = compute_value_map(policy, t, req);
  ASSERT_EQ(a1.action, a2.action);  // the same joint actions
  int differ = 0;
  for (uint8_t j : a1.action) differ += j / kActions != j % kActions;
  EXPECT_GT(differ, 0) << "the robots' greedy actions never differ";
  EXPECT_STREQ(map_kind_name(MapKind::Action2), "greedy actions of robot 2");
  // Drawn: a cell where the robots' actions differ has a different colour in the two maps.
  const int w = 900, h = 800;
  ui::OffscreenRenderer r(w, h);
  ui::SceneTransform tf;
  std::vector<uint8_t> img1, img2;
  for (const ValueMap* m : {&a1, &a2}) {
    const auto& img = r.render([&] {
      tf = ui::fit_scene(t, ImVec2(0, 0), ImVec2(float(w), float(h)));
      ui::draw_value_map(ImGui::GetBackgroundDrawList(), tf, *m, ImVec2(float(w) - 10, 8));
    });
    (m == &a1 ? img1 : img2) = img;
  }
  const int n = a1.request.n;
  int checked = 0, coloured_apart = 0;
  for (int iy = 0; iy < n && checked < 20; ++iy)
    for (int ix = 0; ix < n && checked < 20; ++ix) {
      const uint8_t j = a1.action[size_t(iy * n + ix)];
      if (!std::isfinite(a1.value[size_t(iy * n + ix)]) || j / kActions == j % kActions) continue;
      const ImVec2 p = tf.to_screen(a1.x0 + ix * a1.cell, a1.y0 + iy * a1.cell);
      if (p.x > w - 200 && p.y < 200) continue;  // under the legend
      ++checked;
      coloured_apart += !close_to(pixel(img1, w, p), pixel(img2, w, p), 8);
    }
  EXPECT_GT(checked, 0);
  EXPECT_EQ(coloured_apart, checked);
}

// Steps a hand pulled are marked in the scene, in the colour the Q plot
// shades them in: a band along both robots' paths over those steps alone.
TEST(Render, PulledStepsAreMarkedAlongBothRobotsPaths) {
  TaskConfig t;
  std::vector<Frame> frames(61);
  for (size_t i = 0; i < frames.size(); ++i) {
    const double y = -3 + 0.1 * double(i);
    frames[i].robots[0] = {1.0, y, kPi / 2};
    frames[i].robots[1] = {-1.0, y, kPi / 2};
    frames[i].rod = {0.0, y, 0.0};
  }
  std::vector<uint8_t> pulled(60, 0);
  for (size_t k = 10; k < 20; ++k) pulled[k] = 1;
  const int w = 800, h = 800;
  ui::OffscreenRenderer r(w, h);
  ui::SceneTransform tf;
  const auto& img = r.render([&] {
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    tf = ui::fit_scene(t, ImVec2(0, 0), ImVec2(float(w), float(h)));
    dl->AddRectFilled(ImVec2(0, 0), ImVec2(float(w), float(h)), IM_COL32(255, 255, 255, 255));
    ui::draw_pulled_steps(dl, tf, frames, pulled);
  });
  auto magenta = [&](const Pose2& p) {
    const ImU32 c = pixel(img, w, tf.to_screen(p.x, p.y));
    const int red = int(c & 0xFF), green = int((c >> 8) & 0xFF), blue = int((c >> 16) & 0xFF);
    return red > green + 60 && blue > green + 30;  // pink over white: red and blue over green
  };
  for (int robot = 0; robot < 2; ++robot) {
    EXPECT_TRUE(magenta(frames[15].robots[size_t(robot)]))
        << "robot " << robot + 1 << ", a pulled step";
    EXPECT_FALSE(magenta(frames[40].robots[size_t(robot)]))
        << "robot " << robot + 1 << ", a free one";
    EXPECT_FALSE(magenta(frames[5].robots[size_t(robot)])) << "robot " << robot + 1 << ", before";
  }
}

// A real wall contact (both robots driven into the east wall) drawn at its
// step: red at the contact point and along the push, into the room; at
// another step, nothing.
TEST(Render, ContactMarkersShowWhereAndHowHardAWallPushes) {
  TaskConfig t;
  Env env(t);
  test_util::drive_forward_until_done(env, test_util::kFacingTheEastWall);
  const auto points = env.world().contact_points();
  ASSERT_FALSE(points.empty());
  std::vector<EpisodeRecord::Touch> touches;
  for (const auto& c : points) touches.push_back({7, c});
  // Pushes of a few newtons or more (a robot driven at a wall).
  const auto hardest = *std::max_element(
      points.begin(), points.end(), [](const auto& a, const auto& b) { return a.force < b.force; });
  ASSERT_GE(hardest.force, 1.0);
  const int w = 800, h = 800;
  ui::OffscreenRenderer r(w, h);
  ui::SceneTransform tf;
  auto draw_at = [&](int step) {
    return r.render([&] {
      ImDrawList* dl = ImGui::GetBackgroundDrawList();
      tf = ui::fit_scene(t, ImVec2(0, 0), ImVec2(float(w), float(h)));
      dl->AddRectFilled(ImVec2(0, 0), ImVec2(float(w), float(h)), IM_COL32(255, 255, 255, 255));
      ui::draw_contacts(dl, tf, touches, step);
    });
  };
  auto red = [&](const std::vector<uint8_t>& img, double x, double y) {
    const ImU32 c = pixel(img, w, tf.to_screen(x, y));
    const int rd = int(c & 0xFF), gr = int((c >> 8) & 0xFF), bl = int((c >> 16) & 0xFF);
    return rd > 150 && gr < 120 && bl < 120;
  };
  const auto img = draw_at(7);
  const double len = std::min(1.5, 0.01 * hardest.force);
  EXPECT_TRUE(red(img, hardest.point.x, hardest.point.y));
  EXPECT_TRUE(red(img, hardest.point.x + 0.6 * len * hardest.normal.x,
                  hardest.point.y + 0.6 * len * hardest.normal.y))
      << "along the push, " << hardest.force << " N";
  EXPECT_FALSE(red(img, hardest.point.x + 0.3, hardest.point.y)) << "not into the wall";
  const auto other = draw_at(8);
  EXPECT_FALSE(red(other, hardest.point.x, hardest.point.y));
}
