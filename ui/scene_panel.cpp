// The scene panel: a toolbar (overlay, fit, record, screenshot, UI scale),
// the room with the episode on screen, placement by mouse, pushing a body of
// the running episode, zoom and pan, the value map and its colour scale.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ui/app.h"
#include "ui/fonts.h"
#include "ui/readouts.h"
#include "ui/value_map_view.h"
#include "ui/video.h"

namespace rodcarry::ui {

namespace {
constexpr ImU32 kGreen = IM_COL32(40, 150, 70, 255);
constexpr ImU32 kGrey = IM_COL32(120, 120, 120, 255);
using colors::kHand;

// The steps a person drove (the wheel): a pale teal band under the driven
// robot's path, along each run of driven steps (drawn before the paths, so
// that the robot's own colour stays on top).
void draw_driven_steps(ImDrawList* dl, const SceneTransform& tf, const EpisodeRecord& ep) {
  const size_t n = std::min(ep.driven.size(), ep.frames.empty() ? 0 : ep.frames.size() - 1);
  size_t k = 0;
  while (k < n) {
    const uint8_t who = ep.driven[k];
    if (!who) {
      ++k;
      continue;
    }
    const size_t r = size_t(who - 1);
    std::vector<ImVec2> run = {tf.to_screen(ep.frames[k].robots[r].x, ep.frames[k].robots[r].y)};
    for (; k < n && ep.driven[k] == who; ++k)
      run.push_back(tf.to_screen(ep.frames[k + 1].robots[r].x, ep.frames[k + 1].robots[r].y));
    dl->AddPolyline(run.data(), int(run.size()), colors::with_alpha(colors::kDriven, 85), 0, 9.f);
  }
}

// The part of the assembly at world point p for a frame (robots first).
int part_at(const TaskConfig& task, const Frame& f, Vec2 p) {
  for (int i = 0; i < 2; ++i)
    if (std::hypot(p.x - f.robots[size_t(i)].x, p.y - f.robots[size_t(i)].y) <= task.robot_radius)
      return i;
  const Pose2& r = f.rod;
  const double c = std::cos(r.theta), s = std::sin(r.theta);
  const double along = (p.x - r.x) * c + (p.y - r.y) * s,
               across = -(p.x - r.x) * s + (p.y - r.y) * c;
  if (std::abs(along) <= 0.5 * task.rod_length && std::abs(across) <= 0.15) return 2;
  return -1;
}
Pose2 pose_of(const Frame& f, int part) { return part == 2 ? f.rod : f.robots[size_t(part)]; }
}  // namespace

void App::draw_toolbar(const Snapshot& s) {
  // Each item on the row while it fits, else on the next: at every UI scale
  // the toolbar stays inside the panel.
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  const ImGuiStyle& style = ImGui::GetStyle();
  auto beside = [&](float w) {
    if (ImGui::GetItemRectMax().x + style.ItemSpacing.x + w <= right) ImGui::SameLine();
  };
  auto button_w = [&](const char* label) {
    return ImGui::CalcTextSize(label).x + 2 * style.FramePadding.x;
  };
  const float w_combo = ImGui::GetFontSize() * 9;
  ImGui::SetNextItemWidth(w_combo);
  const char* kinds[] = {"no overlay", "max-Q robot 1",   "max-Q robot 2",
                         "ΔQ",         "actions robot 1", "actions robot 2"};
  int kind = int(view_.overlay);
  if (ImGui::Combo("##overlay", &kind, kinds, int(std::size(kinds)))) view_.overlay = MapKind(kind);
  remember("overlay");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Value map under the scene: the policy's values for every rod-centre position, at the\n"
        "rod angle and headings on screen (or of the placement), with its colour scale.");
  beside(ImGui::GetFrameHeight() + style.ItemInnerSpacing.x + ImGui::CalcTextSize("follow").x);
  ImGui::Checkbox("follow", &view_.follow);
  remember("follow");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Follow the assembly, robots large enough to grab; a wheel zoom or a drag of the view\n"
        "takes the camera (F: the whole room, F again: follow)");
  beside(button_w("Fit view"));
  if (ImGui::Button("Fit view")) view_.fit_room();
  remember("fit");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The whole room (F; F again: follow)");
  beside(std::max(button_w("Record"), button_w("Stop rec.")));
  if (!capture_.video) {
    if (steady_button("Record", {"Record", "Stop rec."})) start_recording();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "Record the window as an MP4 (H.264, through ffmpeg): a frame whenever the scene moves "
          "on");
  } else {
    ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.85f, 0.2f, 0.25f, 1));
    if (steady_button("Stop rec.", {"Record", "Stop rec."})) stop_recording();
    ImGui::PopStyleColor();
  }
  remember("record");
  beside(button_w("Screenshot"));
  if (ImGui::Button("Screenshot")) capture_.screenshot_pending = true;
  remember("screenshot");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Write this window as a PNG in the current directory");
  beside(ImGui::GetFontSize() * 5);
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 5);
  char label[16];
  std::snprintf(label, sizeof label, "%.0f %%", 100 * kUiScales[ui_scale_]);
  if (ImGui::BeginCombo("##scale", label)) {
    for (int i = 0; i < kUiScaleCount; ++i) {
      std::snprintf(label, sizeof label, "%.0f %%", 100 * kUiScales[i]);
      if (ImGui::Selectable(label, i == ui_scale_)) ui_scale_ = i;
    }
    ImGui::EndCombo();
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("%s", "UI scale (Ctrl + and Ctrl -, Ctrl 0: 100 %)");
  remember("scale");
  const float w_wheel = ImGui::GetFontSize() * 8;
  beside(w_wheel);
  ImGui::SetNextItemWidth(w_wheel);
  const char* wheels[] = {"wheel: off", "wheel: robot 1", "wheel: robot 2"};
  int wheel = s.wheel + 1;
  if (ImGui::Combo("##wheel", &wheel, wheels, 3)) take_wheel(wheel - 1);
  remember("wheel");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Drive a robot yourself (keys 1 and 2): the arrow keys or W/A/S/D, or a gamepad's left\n"
        "stick or d-pad; the policy drives the other. Paused, each press drives one step.\n"
        "The Q panel keeps the policy's values for both robots; driven steps are marked teal.");
  const char *kHold = "no key: hold last", *kPolicy = "no key: policy";
  const float w_hold = std::max(ImGui::CalcTextSize(kHold).x, ImGui::CalcTextSize(kPolicy).x) +
                       2 * ImGui::GetStyle().FramePadding.x;
  beside(w_hold);
  if (steady_button(s.wheel_hold ? kHold : kPolicy, {kHold, kPolicy})) {
    const bool hold = !s.wheel_hold;
    act([hold](PendingCommands& c) { c.wheel_hold = hold; });
  }
  remember("wheel hold");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "With no direction held the driven robot holds the last action you drove (hold last),\n"
        "or the policy drives it until you press again (policy). Click to switch.");
}

void App::scene_input(const Snapshot& s, const ImVec2& min, const ImVec2& max) {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetCursorScreenPos(min);
  ImGui::InvisibleButton("scene_canvas", ImVec2(max.x - min.x, max.y - min.y),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  const Vec2 mouse{view_.transform.to_world_x(io.MousePos.x),
                   view_.transform.to_world_y(io.MousePos.y)};
  const Part under = placement_.on ? hit_test(config_.task, placement_.pose, mouse) : Part::None;
  bool on_body = false;
  if (placement_.on) {
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under != Part::None) {
      placement_.dragging = under;
      placement_.drag_from = mouse;
      placement_.drag_start = placement_.pose;
    }
    if (placement_.dragging != Part::None) {
      if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        // From the pose at the press, so the grabbed point follows the mouse exactly.
        placement_.pose = drag(config_.task, placement_.drag_start, placement_.dragging,
                               placement_.drag_from, mouse);
      } else {
        placement_.dragging = Part::None;
      }
    }
    on_body = placement_.dragging != Part::None;
    // The wheel over a part rotates it (5° a notch, 1° with Shift).
    if (hovered && io.MouseWheel != 0 && under != Part::None) {
      placement_.pose =
          rotate(placement_.pose, under, io.MouseWheel * (io.KeyShift ? 1.0 : 5.0) * kPi / 180);
      return;
    }
  }
  // A hand on the running episode: press on a body, drag, release. Paused,
  // the hand holds and each Step (→) steps with it.
  const bool can_pull = !placement_.on && !replay_.record && !s.live.frames.empty() &&
                        (s.activity == Activity::Watching || s.activity == Activity::Training ||
                         (s.activity == Activity::Paused && s.live.outcome == Outcome::Running));
  if (can_pull) {
    const Frame& f = s.live.frames.back();
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      const int part = part_at(config_.task, f, mouse);
      if (part >= 0) {
        const Pose2 p = pose_of(f, part);
        const double c = std::cos(p.theta), sn = std::sin(p.theta);
        push_.anchor = {(mouse.x - p.x) * c + (mouse.y - p.y) * sn,
                        -(mouse.x - p.x) * sn + (mouse.y - p.y) * c};
        push_.part = part;
      }
    }
    if (push_.part >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      push_.target = mouse;
      Push p;
      p.part = push_.part;
      p.anchor = push_.anchor;
      p.target = push_.target;
      session_.command([p](PendingCommands& c) { c.push = p; });
      on_body = true;
    }
  }
  // Released, or the episode under the hand ended or gave way (a placement,
  // a replay, a finished paused episode): the hand lets go.
  if (push_.part >= 0 && (!can_pull || !ImGui::IsMouseDown(ImGuiMouseButton_Left))) {
    push_.part = -1;
    session_.command([](PendingCommands& c) { c.release = true; });
  }
  if (hovered && io.MouseWheel != 0) {
    view_.take_camera();
    // Zoom about the mouse.
    const float f = std::pow(1.15f, io.MouseWheel);
    const float old = view_.zoom;
    view_.zoom = std::clamp(view_.zoom * f, 0.3f, 8.f);
    const ImVec2 c((min.x + max.x) * 0.5f + view_.pan.x, (min.y + max.y) * 0.5f + view_.pan.y);
    const float k = view_.zoom / old;
    view_.pan.x += (io.MousePos.x - c.x) * (1 - k);
    view_.pan.y += (io.MousePos.y - c.y) * (1 - k);
  }
  if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
                                ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
                                (!on_body && ImGui::IsMouseDragging(ImGuiMouseButton_Left)))) {
    view_.take_camera();
    view_.pan.x += io.MouseDelta.x;
    view_.pan.y += io.MouseDelta.y;
  }
}

void SceneViewState::take_camera() {
  if (!follow) return;
  follow = false;
  zoom = transform.scale / fit.scale;
  pan = ImVec2(transform.centre.x - (mid.x + (fit.centre.x - mid.x) * zoom),
               transform.centre.y - (mid.y + (fit.centre.y - mid.y) * zoom));
}

std::optional<WorldBox> App::shown_box(const Snapshot& s) const {
  std::array<Vec2, 2> c;
  if (placement_.on) {
    c = robot_centres(config_.task, placement_.pose.x, placement_.pose.y, placement_.pose.phi);
  } else {
    int step = 0;
    const EpisodeRecord* ep = shown(s, step);
    if (!ep || ep->frames.empty()) return std::nullopt;
    const Frame& f = replay_.record && step >= 0 && step < int(ep->frames.size())
                         ? ep->frames[size_t(step)]
                         : ep->frames.back();
    for (int i = 0; i < 2; ++i) c[size_t(i)] = {f.robots[size_t(i)].x, f.robots[size_t(i)].y};
  }
  const double r = config_.task.robot_radius;
  return WorldBox{std::min(c[0].x, c[1].x) - r, std::min(c[0].y, c[1].y) - r,
                  std::max(c[0].x, c[1].x) + r, std::max(c[0].y, c[1].y) + r};
}

void App::draw_seen(ImDrawList* dl, const Snapshot& s) const {
  // The Observe tab: each robot's view of the three bodies at the step on
  // screen, a cross where it sees each and an arrow for 0.5 s of its velocity.
  int step = 0;
  const EpisodeRecord* ep = shown(s, step);
  if (!ep) return;
  const SceneTransform& tf = view_.transform;
  // Robot 2's view first, its crosses larger, then robot 1's on top: where
  // they agree both show, a small blue cross inside an orange one.
  for (int r = 1; r >= 0; --r) {
    const auto seen = seen_at(*ep, step, r);
    if (!seen) return;
    const ImU32 c = r == 0 ? colors::kRobot1 : colors::kRobot2;
    const float k = 4.f + 3.f * float(r);
    for (int b = 0; b < 3; ++b) {
      const float* o = seen->data() + 6 * b;
      const ImVec2 p = tf.to_screen(o[0], o[1]);
      for (const auto& [col, w] : {std::pair{IM_COL32(255, 255, 255, 230), 4.5f}, {c, 2.f}}) {
        dl->AddLine(ImVec2(p.x - k, p.y - k), ImVec2(p.x + k, p.y + k), col, w);
        dl->AddLine(ImVec2(p.x - k, p.y + k), ImVec2(p.x + k, p.y - k), col, w);
      }
      const ImVec2 q = tf.to_screen(o[0] + 0.5 * o[3], o[1] + 0.5 * o[4]);
      const float dx = q.x - p.x, dy = q.y - p.y, len = std::hypot(dx, dy);
      if (len < 3) continue;
      dl->AddLine(p, q, c, 2.f);
      const float ux = dx / len, uy = dy / len, h = 6.f;
      dl->AddTriangleFilled(q, ImVec2(q.x - h * ux - 0.5f * h * uy, q.y - h * uy + 0.5f * h * ux),
                            ImVec2(q.x - h * ux + 0.5f * h * uy, q.y - h * uy - 0.5f * h * ux), c);
    }
  }
}

void App::draw_value_map(ImDrawList* dl, const Snapshot& s, const ImVec2& min, const ImVec2& max) {
  (void)min;
  if (view_.overlay == MapKind::None || !s.value_map) return;
  ui::draw_value_map(dl, view_.transform, *s.value_map, ImVec2(max.x - 10, min.y + 8));
}

void App::draw_scene(const Snapshot& s) {
  const ImVec2 min = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 max(min.x + avail.x, min.y + avail.y);
  // The room and its floor fit above the caption's band (one line), so that a
  // finished episode's robots, past the doorway, are never under it.
  const float caption_band = ImGui::GetTextLineHeight() + 10;
  const ImVec2 area_max(max.x, std::max(min.y + 50, max.y - caption_band));
  SceneTransform tf = fit_scene(config_.task, min, area_max);
  const ImVec2 mid((min.x + area_max.x) * 0.5f, (min.y + area_max.y) * 0.5f);
  view_.fit = tf;
  view_.mid = mid;
  if (view_.follow) {
    tf.scale = follow_scale(config_.task, tf.scale, kFollowRobotPx);
    const double half_w = 0.5 * (area_max.x - min.x) / tf.scale,
                 half_h = 0.5 * (area_max.y - min.y) / tf.scale;
    const WorldBox world = scene_extent(config_.task);
    const auto box = shown_box(s);
    const bool holding = placement_.dragging != Part::None || push_.part >= 0;
    if (box && !holding) {
      if (!view_.centred)  // the first assembly seen: centred on it
        view_.centre = {0.5 * (box->x0 + box->x1), 0.5 * (box->y0 + box->y1)};
      view_.centre = follow_centre(view_.centre, *box, half_w, half_h, world, 1.0);
      view_.centred = true;
    } else if (!box) {
      view_.centre = follow_centre(view_.centre, world, half_w, half_h, world, 0.0);
    }
    tf.centre =
        ImVec2(mid.x - float(view_.centre.x) * tf.scale, mid.y + float(view_.centre.y) * tf.scale);
  } else {
    // Zoom and pan about the view's centre.
    tf.centre = ImVec2(mid.x + (tf.centre.x - mid.x) * view_.zoom + view_.pan.x,
                       mid.y + (tf.centre.y - mid.y) * view_.zoom + view_.pan.y);
    tf.scale *= view_.zoom;
  }
  view_.transform = tf;
  scene_input(s, min, max);
  view_.transform = tf;

  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->PushClipRect(min, max, true);
  // Two layers: the room (and the exit line's label, placed once the
  // caption is known) under everything else.
  dl->ChannelsSplit(2);
  dl->ChannelsSetCurrent(0);
  dl->AddRectFilled(min, max, colors::kBackground);
  draw_room(dl, tf, config_.task);
  dl->ChannelsSetCurrent(1);
  draw_value_map(dl, s, min, max);
  std::string caption;
  ImU32 caption_colour = colors::kText;
  if (placement_.on) {
    const auto problem = placement_problem(config_.task, placement_.pose);
    const auto c =
        robot_centres(config_.task, placement_.pose.x, placement_.pose.y, placement_.pose.phi);
    const Part bad = problem ? Part(problem->part) : Part::None;
    draw_rod(dl, tf, config_.task, Pose2{placement_.pose.x, placement_.pose.y, placement_.pose.phi},
             bad == Part::Rod ? colors::kInvalid : colors::kRod, 4.f);
    draw_robot(dl, tf, config_.task, Pose2{c[0].x, c[0].y, placement_.pose.theta1},
               bad == Part::Robot1 ? colors::kInvalid : colors::kRobot1);
    draw_robot(dl, tf, config_.task, Pose2{c[1].x, c[1].y, placement_.pose.theta2},
               bad == Part::Robot2 ? colors::kInvalid : colors::kRobot2);
    if (bad == Part::Robot1 || bad == Part::Robot2) {
      const Vec2 p = c[size_t(bad == Part::Robot1 ? 0 : 1)];
      dl->AddCircle(tf.to_screen(p.x, p.y), float(config_.task.robot_radius) * tf.scale + 5,
                    colors::kInvalid, 32, 3.f);
    }
    caption = problem ? "invalid start: " + problem->message
                      : "valid start: drag a robot or the rod, wheel to rotate";
    caption_colour = problem ? colors::kInvalid : kGreen;
  } else {
    int step = 0;
    const EpisodeRecord* ep = shown(s, step);
    // A branch (replayed or running) is drawn beside the episode it was branched from.
    if (ep && ep->branch_of && (replay_.record || !ep->frames.empty()))
      if (const auto original = find_record(s, ep->branch_of))
        draw_episode_ghost(dl, tf, config_.task, original->frames);
    if (replay_.record && ep) {
      draw_driven_steps(dl, tf, *ep);
      draw_pulled_steps(dl, tf, ep->frames, ep->perturbed);
      draw_replay(dl, tf, config_.task, ep->frames, step, 10);
      draw_contacts(dl, tf, ep->contacts, step);
      caption = "replay #" + std::to_string(ep->id) + ": " + ep->source + ", " +
                outcome_name(ep->outcome) + " in " + std::to_string(ep->steps) + " steps · " +
                step_text(*ep, step);
    } else if (ep && !ep->frames.empty()) {
      draw_driven_steps(dl, tf, *ep);
      draw_pulled_steps(dl, tf, ep->frames, ep->perturbed);
      if (s.activity == Activity::Paused && ep->outcome != Outcome::Running)
        draw_episode(dl, tf, config_.task, ep->frames, 10);
      else
        draw_live(dl, tf, config_.task, ep->frames, 200);
      draw_contacts(dl, tf, ep->contacts, int(ep->frames.size()) - 1);
      if (s.wheel >= 0 && ep->outcome == Outcome::Running) {
        // The robot the person drives: ringed.
        const Pose2& p = ep->frames.back().robots[size_t(s.wheel)];
        dl->AddCircle(tf.to_screen(p.x, p.y), float(config_.task.robot_radius) * tf.scale + 5,
                      colors::kDriven, 32, 3.f);
      }
      if (push_.part >= 0) {  // the hand: from the grabbed point to the mouse
        const Pose2 p = pose_of(ep->frames.back(), push_.part);
        const double c = std::cos(p.theta), sn = std::sin(p.theta);
        const Vec2 g{p.x + c * push_.anchor.x - sn * push_.anchor.y,
                     p.y + sn * push_.anchor.x + c * push_.anchor.y};
        dl->AddLine(tf.to_screen(g.x, g.y), tf.to_screen(push_.target.x, push_.target.y), kHand,
                    2.5f);
        dl->AddCircleFilled(tf.to_screen(push_.target.x, push_.target.y), 5.f, kHand);
      }
      std::string hint = s.activity != Activity::Paused ? "   (drag a robot or the rod to pull it)"
                         : ep->outcome == Outcome::Running
                             ? "   (drag a robot or the rod and press → to pull it a step)"
                             : "";
      if (s.wheel >= 0 && ep->outcome == Outcome::Running)
        hint = " · robot " + std::to_string(s.wheel + 1) + " yours: ↑↓←→ or W/A/S/D" +
               (s.activity == Activity::Paused ? ", a press drives a step, Space runs"
                : s.wheel_hold                 ? "; no key: it holds the last action"
                                               : "; no key: the policy drives it");
      caption = branch_caption(*ep) + activity_line(s) + " · " +
                step_text(*ep, int(ep->frames.size()) - 1) + hint;
    } else {
      caption = "no policy: load a model or start training";
    }
  }
  if (controls_.tab == 5 && !placement_.on) draw_seen(dl, s);
  // On a pale band, so that a robot driven under it leaves it legible; a
  // caption wider than the scene (a large UI scale) wraps upwards, whole.
  const float wrap = std::max(50.f, max.x - min.x - 24);
  const ImVec2 size = ImGui::CalcTextSize(caption.c_str(), nullptr, false, wrap);
  const ImVec2 at(min.x + 8, max.y - size.y - 6);
  {
    // Name the faint line south of the doorway: a robot past it is out.
    // Only whole and clear of the caption's band (the follow view can cut it,
    // a caption of two lines can reach it).
    const double o = config_.task.room_half_size + config_.task.wall_thickness;
    const ImVec2 start = tf.to_screen(-o, -o - config_.task.robot_radius),
                 end = tf.to_screen(o, -o - config_.task.robot_radius);
    const char* label = "exit line";
    const ImVec2 sz = ImGui::CalcTextSize(label);
    // At the right end of the part of the line in view, if that part is
    // long enough to be seen as the line the label names.
    const float from = std::max(start.x, min.x), to = std::min(end.x, max.x);
    const ImVec2 p(to - sz.x - 4, end.y + 3);
    const bool clear_of_caption = p.y + sz.y <= at.y - 2 || p.x >= at.x + size.x + 4;
    rects_.erase("exit line");
    if (p.y + sz.y <= max.y && p.y >= min.y && to - from >= 2 * sz.x && clear_of_caption) {
      dl->ChannelsSetCurrent(0);  // under the robots and paths
      dl->AddText(p, colors::with_alpha(colors::kWall, 150), label);
      dl->ChannelsSetCurrent(1);
      rects_["exit line"] = {p, ImVec2(p.x + sz.x, p.y + sz.y)};
    }
  }
  dl->AddRectFilled(ImVec2(at.x - 4, at.y - 2), ImVec2(at.x + size.x + 4, at.y + size.y + 2),
                    IM_COL32(250, 250, 245, 210), 3.f);
  caption_ = caption;
  rects_["caption"] = {ImVec2(at.x - 4, at.y - 2), ImVec2(at.x + size.x + 4, at.y + size.y + 2)};
  dl->AddText(ImGui::GetFont(), ImGui::GetFontSize(), at, caption_colour, caption.c_str(), nullptr,
              wrap);
  dl->ChannelsMerge();
  dl->PopClipRect();
}

}  // namespace rodcarry::ui
