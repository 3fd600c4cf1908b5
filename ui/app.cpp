#include "ui/app.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/sim/error.h"
#include "ui/offscreen.h"
#include "ui/plot.h"

namespace rodcarry::ui {

namespace {
const char* kActionNames[] = {"fwd-left", "fwd-right", "back-left", "back-right"};
constexpr ImU32 kDq = IM_COL32(120, 60, 170, 255);
constexpr ImU32 kGreen = IM_COL32(40, 150, 70, 255);
constexpr ImU32 kGrey = IM_COL32(120, 120, 120, 255);

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
}  // namespace

const std::vector<double>& app_speeds() {
  static const std::vector<double> s = {1, 2, 5, 20, 0};
  return s;
}

App::App(Session& session, const Config& config, AppOptions options)
    : session_(session), config_(config), options_(std::move(options)) {
  const std::string file = options_.presets_file.empty() ? asset_path("presets/cases.toml") : options_.presets_file;
  try {
    cases_ = load_presets(file, config_.task);
  } catch (const std::exception& e) {
    cases_error_ = e.what();
  }
  algo_ = int(options_.default_algo);
  std::snprintf(save_path_, sizeof save_path_, "%s", "my_model");
  std::snprintf(presets_path_, sizeof presets_path_, "%s", options_.user_presets.c_str());
  place_ = cases_.empty() ? perpendicular_start(0, 2, 0) : cases_.front().start;
  snap_ = session_.snapshot();
}

void App::enter_placement(const InitialCondition& ic) {
  placing_ = true;
  place_ = ic;
  replay_ = -1;
}

const EpisodeRecord* App::shown_episode(const Snapshot& s, int& step) const {
  if (replay_ >= 0 && replay_ < int(s.recorded.size())) {
    const EpisodeRecord* e = s.recorded[size_t(replay_)].get();
    step = std::min(replay_step_, int(e->frames.size()) - 1);
    return e;
  }
  step = int(s.live.frames.size()) - 1;
  return &s.live;
}

void App::frame() {
  snap_ = session_.snapshot();
  const Snapshot& s = *snap_;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.KeyCtrl && ImGui::IsKeyPressed('Q', false)) quit_ = true;
  if (replay_ >= int(s.recorded.size())) replay_ = -1;
  const ImVec2 size = io.DisplaySize;
  const float right_w = std::max(380.f, 0.3f * size.x);
  const float scene_h = std::floor(0.64f * size.y);
  // No window backgrounds: the frame is cleared to the window colour and every
  // panel paints its own area, so each pixel is filled about once (software GL
  // pays for every covered pixel).
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBackground;

  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(size.x - right_w, scene_h));
  ImGui::Begin("Scene", nullptr, fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  draw_scene(s);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(0, scene_h));
  ImGui::SetNextWindowSize(ImVec2(size.x - right_w, size.y - scene_h));
  ImGui::Begin("Plots", nullptr, fixed | ImGuiWindowFlags_NoScrollbar);
  draw_plots(s);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(size.x - right_w, 0));
  ImGui::SetNextWindowSize(ImVec2(right_w, size.y));
  ImGui::Begin("Controls", nullptr, fixed);
  draw_controls(s);
  ImGui::End();
}

void App::scene_input(const ImVec2& min, const ImVec2& max) {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetCursorScreenPos(min);
  ImGui::InvisibleButton("scene_canvas", ImVec2(max.x - min.x, max.y - min.y),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  const Vec2 mouse{scene_tf_.to_world_x(io.MousePos.x), scene_tf_.to_world_y(io.MousePos.y)};
  const Part under = placing_ ? hit_test(config_.task, place_, mouse) : Part::None;
  if (placing_) {
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under != Part::None) {
      dragging_ = under;
      drag_from_ = mouse;
      drag_start_ = place_;
    }
    if (dragging_ != Part::None) {
      if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        // From the pose at the press, so the grabbed point follows the mouse exactly.
        place_ = drag(config_.task, drag_start_, dragging_, drag_from_, mouse);
      } else {
        dragging_ = Part::None;
      }
    }
    // The wheel over a part rotates it (5° a notch, 1° with Shift).
    if (hovered && io.MouseWheel != 0 && under != Part::None) {
      place_ = rotate(place_, under, io.MouseWheel * (io.KeyShift ? 1.0 : 5.0) * kPi / 180);
      return;
    }
  }
  if (hovered && io.MouseWheel != 0) {
    // Zoom about the mouse.
    const float f = std::pow(1.15f, io.MouseWheel);
    const float old = zoom_;
    zoom_ = std::clamp(zoom_ * f, 0.3f, 8.f);
    const ImVec2 c((min.x + max.x) * 0.5f + pan_.x, (min.y + max.y) * 0.5f + pan_.y);
    const float k = zoom_ / old;
    pan_.x += (io.MousePos.x - c.x) * (1 - k);
    pan_.y += (io.MousePos.y - c.y) * (1 - k);
  }
  if (ImGui::IsItemActive() &&
      (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
       (!placing_ && ImGui::IsMouseDragging(ImGuiMouseButton_Left)))) {
    pan_.x += io.MouseDelta.x;
    pan_.y += io.MouseDelta.y;
  }
}

void App::draw_scene(const Snapshot& s) {
  const ImVec2 min = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 max(min.x + avail.x, min.y + avail.y);
  SceneTransform tf = fit_scene(config_.task, min, max);
  // Zoom and pan about the view's centre.
  const ImVec2 mid((min.x + max.x) * 0.5f, (min.y + max.y) * 0.5f);
  tf.centre = ImVec2(mid.x + (tf.centre.x - mid.x) * zoom_ + pan_.x, mid.y + (tf.centre.y - mid.y) * zoom_ + pan_.y);
  tf.scale *= zoom_;
  scene_tf_ = tf;
  scene_input(min, max);
  scene_tf_ = tf;

  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->PushClipRect(min, max, true);
  dl->AddRectFilled(min, max, colors::kBackground);
  draw_room(dl, tf, config_.task);
  std::string caption;
  if (placing_) {
    const auto problem = placement_problem(config_.task, place_);
    const auto c = robot_centres(config_.task, place_.x, place_.y, place_.phi);
    const Part bad = problem ? Part(problem->part) : Part::None;
    const Pose2 rod{place_.x, place_.y, place_.phi};
    draw_rod(dl, tf, config_.task, rod, bad == Part::Rod ? colors::kInvalid : colors::kRod, 4.f);
    const Pose2 r1{c[0].x, c[0].y, place_.theta1}, r2{c[1].x, c[1].y, place_.theta2};
    draw_robot(dl, tf, config_.task, r1, bad == Part::Robot1 ? colors::kInvalid : colors::kRobot1);
    draw_robot(dl, tf, config_.task, r2, bad == Part::Robot2 ? colors::kInvalid : colors::kRobot2);
    if (bad == Part::Robot1 || bad == Part::Robot2) {
      const Vec2 p = c[size_t(bad == Part::Robot1 ? 0 : 1)];
      dl->AddCircle(tf.to_screen(p.x, p.y), float(config_.task.robot_radius) * tf.scale + 5, colors::kInvalid, 32, 3.f);
    }
    caption = problem ? "invalid start: " + problem->message : "valid start: drag a robot or the rod, wheel to rotate";
    dl->AddText(ImVec2(min.x + 8, max.y - ImGui::GetTextLineHeight() - 6), problem ? colors::kInvalid : kGreen,
                caption.c_str());
  } else {
    int step = 0;
    const EpisodeRecord* ep = shown_episode(s, step);
    if (replay_ >= 0 && ep) {
      // A recorded episode: the paper-style figure, with the robots at the scrubbed step.
      draw_episode(dl, tf, config_.task, ep->frames, 10);
      if (step >= 0 && step < int(ep->frames.size())) {
        const Frame& f = ep->frames[size_t(step)];
        draw_rod(dl, tf, config_.task, f.rod, colors::kRod, 4.f);
        draw_robot(dl, tf, config_.task, f.robots[0], colors::kRobot1);
        draw_robot(dl, tf, config_.task, f.robots[1], colors::kRobot2);
      }
      caption = "replay: " + ep->source + ", " + outcome_name(ep->outcome) + " in " + std::to_string(ep->steps) +
                " steps, step " + std::to_string(step);
    } else if (ep && !ep->frames.empty()) {
      if (s.activity == Activity::Paused && ep->outcome != Outcome::Running) draw_episode(dl, tf, config_.task, ep->frames, 10);
      else draw_live(dl, tf, config_.task, ep->frames, 200);
      caption = std::string(activity_name(s.activity)) + (s.algo ? std::string(" · ") + name_of(*s.algo) : std::string()) + " · step " +
                std::to_string(ep->frames.size() - 1);
    } else {
      caption = "no policy: load a model or start training";
    }
    dl->AddText(ImVec2(min.x + 8, max.y - ImGui::GetTextLineHeight() - 6), colors::kText, caption.c_str());
  }
  const std::string zoom = "zoom " + fmt("%.2f", zoom_) + "  (wheel: zoom, right-drag: pan)";
  dl->AddText(ImVec2(max.x - ImGui::CalcTextSize(zoom.c_str()).x - 8, min.y + 4), kGrey, zoom.c_str());
  dl->PopClipRect();
}

void App::draw_plots(const Snapshot& s) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 min = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  const float gap = 6, w = (avail.x - 2 * gap) / 3, h = (avail.y - gap) / 2;
  int step = 0;
  const EpisodeRecord* ep = placing_ ? nullptr : shown_episode(s, step);
  auto cell = [&](int i, ImVec2& a, ImVec2& b) {
    a = ImVec2(min.x + float(i % 3) * (w + gap), min.y + float(i / 3) * (h + gap));
    b = ImVec2(a.x + w, a.y + h);
  };
  ImVec2 a, b;
  // 1: the shown episode's max-Q of both robots and the running ΔQ.
  {
    cell(0, a, b);
    std::vector<Series> q(3);
    q[0] = {"robot 1 max Q", {}, colors::kRobot1};
    q[1] = {"robot 2 max Q", {}, colors::kRobot2};
    q[2] = {"running dQ", {}, kDq};
    if (ep) {
      double sum = 0;
      for (size_t i = 0; i < ep->max_q.size(); ++i) {
        q[0].y.push_back(ep->max_q[i][0]);
        q[1].y.push_back(ep->max_q[i][1]);
        sum += std::abs(ep->max_q[i][0] - ep->max_q[i][1]);
        q[2].y.push_back(float(sum / double(i + 1)));
      }
    }
    PlotOptions opt;
    opt.title = replay_ >= 0 ? "Q along the replayed episode" : "Q along the current episode";
    opt.x_label = "step";
    const size_t n = q[0].y.size();
    opt.hover = plot_hover_index(a, b, q, opt, n, mouse);
    if (opt.hover < 0 && replay_ >= 0) opt.hover = std::min(step, int(n) - 1);
    draw_plot(dl, a, b, q, opt);
  }
  auto history = [&](int i, const char* title, const std::vector<float>& y, ImU32 color, const char* label,
                     bool unit = false) {
    cell(i, a, b);
    std::vector<Series> one(1);
    one[0] = {label, y, color};
    PlotOptions opt;
    opt.title = title;
    opt.x_label = "episode";
    opt.fixed_y = unit;
    opt.hover = plot_hover_index(a, b, one, opt, y.size(), mouse);
    draw_plot(dl, a, b, one, opt);
  };
  auto column = [&](HistoryField f) {
    std::vector<float> y(s.history.size());
    for (size_t i = 0; i < y.size(); ++i) y[i] = history_value(s.history[i], f);
    return y;
  };
  history(1, "averaged total reward R_m", column(HistoryField::AvgReturn), colors::kRobot1, "R_m");
  history(2, "success rate, last 100 episodes", column(HistoryField::Success100), kGreen, "success", true);
  history(3, "dQ per training episode", column(HistoryField::DeltaQ), kDq, "dQ");
  history(4, "TD loss", column(HistoryField::Loss), colors::kRobot2, "loss");
  history(5, "exploration epsilon", column(HistoryField::Epsilon), kGrey, "eps", true);
  ImGui::Dummy(avail);
}

void App::draw_action_q(const Snapshot& s, const EpisodeRecord& ep, int step) {
  const int A = ep.actions, C = ep.controllers;
  const size_t per = size_t(A) * C;
  if (ep.action_q.size() < per) {
    ImGui::TextDisabled("no Q-values yet");
    return;
  }
  // The step's values (the live episode: the latest).
  size_t k = ep.action_q.size() / per - 1;
  if (replay_ >= 0) k = std::min(k, size_t(std::max(0, step)));
  const float* q = ep.action_q.data() + k * per;
  (void)s;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float lh = ImGui::GetTextLineHeight();
  const float width = ImGui::GetContentRegionAvail().x;
  float lo = 1e30f, hi = -1e30f;
  for (size_t i = 0; i < per; ++i) lo = std::min(lo, q[i]), hi = std::max(hi, q[i]);
  if (hi - lo < 1e-3f) hi = lo + 1;
  const float base = lo - 0.1f * (hi - lo);
  auto bars = [&](int c, const char* title, ImU32 color) {
    ImGui::Text("%s", title);
    const int rows = C == 1 ? 16 : 4;
    const ImVec2 o = ImGui::GetCursorScreenPos();
    const float row_h = C == 1 ? lh * 0.85f : lh + 2;
    int best = 0;
    for (int a = 1; a < rows; ++a)
      if (q[c * A + a] > q[c * A + best]) best = a;
    for (int a = 0; a < rows; ++a) {
      const float v = q[c * A + a];
      const float y = o.y + float(a) * row_h;
      const float x0 = o.x + 120, x1 = x0 + (width - 250) * (v - base) / (hi - base);
      std::string name = C == 1 ? std::string(kActionNames[a / 4]) + " / " + kActionNames[a % 4] : kActionNames[a];
      dl->AddText(ImVec2(o.x, y), a == best ? colors::kText : kGrey, name.c_str());
      dl->AddRectFilled(ImVec2(x0, y + 2), ImVec2(std::max(x0 + 1, x1), y + row_h - 2),
                        a == best ? color : colors::with_alpha(color, 90));
      const std::string t = fmt("%.1f", v) + (a == best ? "  greedy" : "");
      dl->AddText(ImVec2(std::max(x0 + 1, x1) + 4, y), colors::kText, t.c_str());
    }
    ImGui::Dummy(ImVec2(width, float(rows) * row_h));
  };
  if (C == 1) {
    bars(0, "joint actions (robot 1 / robot 2)", colors::kRobot1);
  } else {
    bars(0, "robot 1", colors::kRobot1);
    bars(1, "robot 2", colors::kRobot2);
  }
}

void App::draw_controls(const Snapshot& s) {
  // Status line.
  ImGui::Text("%s%s%s", activity_name(s.activity), s.algo ? " · " : "", s.algo ? name_of(*s.algo) : "");
  if (!s.status.empty()) {
    const bool err = bool(s.error);
    if (err) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.8f, 0.1f, 0.1f, 1));
    ImGui::TextWrapped("%s", s.status.c_str());
    if (err) ImGui::PopStyleColor();
  }
  ImGui::Separator();
  if (ImGui::CollapsingHeader("Training", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::BeginDisabled(s.has_trainer);
    ImGui::SetNextItemWidth(160);
    ImGui::Combo("algorithm", &algo_, EnumNames<Algo>::names.data(), int(EnumNames<Algo>::names.size()));
    ImGui::EndDisabled();
    if (!s.has_trainer) {
      if (ImGui::Button("Start training")) {
        const Algo a = Algo(algo_);
        session_.command([&](PendingCommands& c) { c.start_training = a; });
        speed_ = int(app_speeds().size()) - 1;
      }
    } else if (ImGui::Button("Stop")) {
      session_.command([](PendingCommands& c) { c.stop = true; });
    }
    ImGui::SameLine();
    if (s.activity == Activity::Paused || s.activity == Activity::Idle) {
      if (ImGui::Button("Resume")) session_.command([](PendingCommands& c) { c.resume = true; });
      ImGui::SameLine();
      if (ImGui::Button("Step")) session_.command([](PendingCommands& c) { c.single_step = true; });
    } else if (ImGui::Button("Pause")) {
      session_.command([](PendingCommands& c) { c.pause = true; });
    }
    ImGui::SameLine();
    if (ImGui::Button("Reset")) session_.command([](PendingCommands& c) { c.reset = true; });
    // Speed.
    const auto& speeds = app_speeds();
    for (size_t i = 0; i < speeds.size(); ++i)
      if (speeds[i] == s.speed) speed_ = int(i);
    const std::string label = speeds[size_t(speed_)] == 0 ? "max" : fmt("x%.0f", speeds[size_t(speed_)]);
    ImGui::SetNextItemWidth(160);
    if (ImGui::BeginCombo("speed", label.c_str())) {
      for (size_t i = 0; i < speeds.size(); ++i) {
        const std::string l = speeds[i] == 0 ? "as fast as possible" : fmt("x%.0f real time", speeds[i]);
        if (ImGui::Selectable(l.c_str(), int(i) == speed_)) {
          speed_ = int(i);
          const double v = speeds[i];
          session_.command([v](PendingCommands& c) { c.speed = v; });
        }
      }
      ImGui::EndCombo();
    }
    ImGui::Text("interactions %lld   episodes %lld", (long long)s.interactions, (long long)s.episodes);
    if (s.epsilon) ImGui::Text("epsilon %.3f   loss %.4g", *s.epsilon, s.loss.value_or(0));
    else ImGui::TextDisabled("epsilon -   loss -");
    if (s.steps_per_s) ImGui::Text("%.0f env steps/s", *s.steps_per_s);
    else ImGui::TextDisabled("- env steps/s");
    if (!s.run_dir.empty()) ImGui::TextWrapped("run: %s", s.run_dir.c_str());
  }
  if (ImGui::CollapsingHeader("Model", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::TextWrapped("policy: %s", s.has_policy ? s.model_source.c_str() : "none");
    ImGui::SetNextItemWidth(-90);
    ImGui::InputText("##model", model_path_, sizeof model_path_);
    ImGui::SameLine();
    if (ImGui::Button("Load")) {
      const std::string p = model_path_;
      session_.command([p](PendingCommands& c) { c.load_model = p; });
    }
    ImGui::SetNextItemWidth(-90);
    ImGui::InputText("##save", save_path_, sizeof save_path_);
    ImGui::SameLine();
    if (ImGui::Button("Save")) {
      const std::string p = save_path_;
      session_.command([p](PendingCommands& c) { c.save_model = p; });
    }
  }
  if (ImGui::CollapsingHeader("Placement", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Checkbox("place the robots by hand", &placing_)) replay_ = -1;
    if (placing_) {
      float v[5] = {float(place_.x), float(place_.y), float(place_.phi), float(place_.theta1), float(place_.theta2)};
      bool changed = false;
      ImGui::SetNextItemWidth(-120);
      changed |= ImGui::DragFloat2("rod centre", v, 0.02f, -6, 6, "%.2f");
      ImGui::SetNextItemWidth(-120);
      changed |= ImGui::SliderAngle("rod angle", &v[2], -180, 180);
      ImGui::SetNextItemWidth(-120);
      changed |= ImGui::SliderAngle("robot 1 heading", &v[3], -180, 180);
      ImGui::SetNextItemWidth(-120);
      changed |= ImGui::SliderAngle("robot 2 heading", &v[4], -180, 180);
      if (changed) place_ = {v[0], v[1], v[2], v[3], v[4]};
      const auto problem = placement_problem(config_.task, place_);
      ImGui::PushStyleColor(ImGuiCol_Text, problem ? ImVec4(0.85f, 0.1f, 0.15f, 1) : ImVec4(0.15f, 0.6f, 0.25f, 1));
      if (problem) ImGui::TextWrapped("invalid: %s", problem->message.c_str());
      else ImGui::TextUnformatted("valid start");
      ImGui::PopStyleColor();
      ImGui::BeginDisabled(problem.has_value() || !(s.has_policy || s.has_trainer));
      if (ImGui::Button("Run the policy from here")) {
        const InitialCondition ic = place_;
        session_.command([ic](PendingCommands& c) { c.run_from = ic; });
        placing_ = false;
      }
      ImGui::EndDisabled();
    }
    ImGui::TextUnformatted("shipped cases:");
    if (!cases_error_.empty()) ImGui::TextWrapped("%s", cases_error_.c_str());
    for (size_t i = 0; i < cases_.size(); ++i) {
      if (i % 5) ImGui::SameLine();
      const std::string l = "case " + std::to_string(i + 1);
      if (ImGui::Button(l.c_str())) enter_placement(cases_[i].start);
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", cases_[i].name.c_str());
    }
    // User presets: save the current placement, load a file.
    ImGui::SetNextItemWidth(-120);
    ImGui::InputText("presets file", presets_path_, sizeof presets_path_);
    if (ImGui::Button("Add placement to file")) {
      try {
        std::vector<Preset> all;
        try {
          all = load_presets(presets_path_, config_.task);
        } catch (const InputError&) {
          all.clear();  // a new file
        }
        if (auto p = placement_problem(config_.task, place_)) throw InputError("not saved: " + p->message);
        all.push_back({"start " + std::to_string(all.size() + 1), place_});
        save_presets(presets_path_, all);
        preset_message_ = "saved " + std::to_string(all.size()) + " presets in " + std::string(presets_path_);
      } catch (const std::exception& e) {
        preset_message_ = e.what();
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Load file")) {
      try {
        user_presets_ = load_presets(presets_path_, config_.task);
        preset_message_ = "loaded " + std::to_string(user_presets_.size()) + " presets";
      } catch (const std::exception& e) {
        preset_message_ = e.what();
      }
    }
    for (size_t i = 0; i < user_presets_.size(); ++i) {
      if (i % 4) ImGui::SameLine();
      if (ImGui::Button((user_presets_[i].name + "##u" + std::to_string(i)).c_str())) enter_placement(user_presets_[i].start);
    }
    if (!preset_message_.empty()) ImGui::TextWrapped("%s", preset_message_.c_str());
  }
  if (ImGui::CollapsingHeader("Q-values now", ImGuiTreeNodeFlags_DefaultOpen)) {
    int step = 0;
    const EpisodeRecord* ep = shown_episode(s, step);
    if (ep && !placing_) draw_action_q(s, *ep, step);
    if (s.has_trainer || s.has_policy) ImGui::Text("running dQ %.2f", s.running_dq);
  }
  if (ImGui::CollapsingHeader("Replay", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (s.recorded.empty()) {
      ImGui::TextDisabled("no finished episode yet");
    } else {
      std::string cur = replay_ < 0 ? "live" : "episode " + std::to_string(replay_ + 1);
      ImGui::SetNextItemWidth(-120);
      if (ImGui::BeginCombo("episode", cur.c_str())) {
        if (ImGui::Selectable("live", replay_ < 0)) replay_ = -1;
        for (int i = int(s.recorded.size()) - 1; i >= 0; --i) {
          const auto& r = *s.recorded[size_t(i)];
          const std::string l = std::to_string(i + 1) + ": " + outcome_name(r.outcome) + ", " +
                                std::to_string(r.steps) + " steps, " + r.source;
          if (ImGui::Selectable(l.c_str(), replay_ == i)) {
            replay_ = i;
            replay_step_ = 0;
            placing_ = false;
          }
        }
        ImGui::EndCombo();
      }
      if (replay_ >= 0) {
        const auto& r = *s.recorded[size_t(replay_)];
        ImGui::SetNextItemWidth(-120);
        ImGui::SliderInt("step", &replay_step_, 0, std::max(0, int(r.frames.size()) - 1));
        ImGui::Text("%s in %d steps, %.1f m, dQ %.2f", outcome_name(r.outcome), r.steps, r.distance, r.delta_q);
      }
    }
  }
}

void App::take_pixels(const std::vector<uint8_t>& rgba, int width, int height) {
  const std::string path = screenshot_path_;
  screenshot_path_.clear();
  try {
    write_png(path, width, height, rgba);
    screenshot_message_ = "wrote " + path;
  } catch (const std::exception& e) {
    screenshot_message_ = e.what();
  }
}

}  // namespace rodcarry::ui
