#include "ui/app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "core/sim/assets.h"
#include "core/sim/error.h"
#include "ui/fonts.h"
#include "ui/offscreen.h"
#include "ui/video.h"

namespace rodcarry::ui {

namespace fs = std::filesystem;

const std::vector<double>& app_speeds() {
  static const std::vector<double> s = {0.25, 0.5, 1, 2, 5, 20, 0};
  return s;
}

std::string speed_label(double speed) {
  if (speed <= 0) return "as fast as possible";
  if (speed == 0.25) return "×¼ (slow motion)";
  if (speed == 0.5) return "×½ (slow motion)";
  char buf[48];
  std::snprintf(buf, sizeof buf, "×%g real time", speed);
  return buf;
}

App::App(Session& session, const Config& config, AppOptions options)
    : session_(session), config_(config), options_(std::move(options)) {
  const std::string file =
      options_.presets_file.empty() ? asset_path("presets/cases.toml") : options_.presets_file;
  try {
    cases_ = load_presets(file, config_.task);
  } catch (const std::exception& e) {
    cases_error_ = e.what();
  }
  controls_.algo = int(options_.default_algo);
  ui_scale_ = std::clamp(options_.ui_scale, 0, kUiScaleCount - 1);
  view_.overlay = options_.overlay;
  std::snprintf(controls_.model_path, sizeof controls_.model_path, "%s",
                options_.model_dir.c_str());
  std::snprintf(controls_.save_path, sizeof controls_.save_path, "%s", "my_model");
  std::snprintf(controls_.presets_path, sizeof controls_.presets_path, "%s",
                options_.user_presets.c_str());
  placement_.pose = cases_.empty() ? perpendicular_start(0, 2, 0) : cases_.front().start;
  snap_ = session_.snapshot();
}

App::~App() = default;

void App::enter_placement(const InitialCondition& ic) {
  placement_.on = true;
  placement_.branch.reset();
  placement_.pose = ic;
  replay_.record.reset();
  controls_.tab = 1;  // the Placement tab, with its sliders and the reason a start is refused
}

bool ReplayState::is_pinned(uint64_t id) const {
  return std::any_of(pinned.begin(), pinned.end(), [id](const auto& r) { return r->id == id; });
}

std::shared_ptr<const EpisodeRecord> App::find_record(const Snapshot& s, uint64_t id) const {
  for (const auto* list : {&s.recorded, &s.failures})
    for (const auto& r : *list)
      if (r->id == id) return r;
  for (const auto* list : {&replay_.pinned, &branched_from_})
    for (const auto& r : *list)
      if (r->id == id) return r;
  return nullptr;
}

void App::keep_original(const std::shared_ptr<const EpisodeRecord>& r) {
  if (!r || std::any_of(branched_from_.begin(), branched_from_.end(),
                        [&](const auto& k) { return k->id == r->id; }))
    return;
  branched_from_.push_back(r);
  if (branched_from_.size() > kBranchOriginals) branched_from_.erase(branched_from_.begin());
}

void App::select_replay(uint64_t id) {
  if (const auto r = find_record(*snap_, id)) {
    replay_.record = r;
    replay_.step = 0;
    replay_.playing = false;
    placement_.on = false;
  }
}

namespace {
double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

bool App::calm() const {
  if (!snap_ || snap_->activity != Activity::Training) return false;
  if (replay_.playing || capture_.video || push_.part >= 0 || snap_->wheel >= 0 ||
      placement_.dragging != Part::None)
    return false;
  return steady_seconds() - last_input_ >= kCalmAfter;
}

void App::seek_replay(int step) {
  if (!replay_.record) return;
  replay_.step = std::clamp(step, 0, std::max(0, int(replay_.record->frames.size()) - 1));
  replay_.playing = false;
}

bool steady_button(const char* label, std::initializer_list<const char*> labels) {
  float w = 0;
  for (const char* l : labels) w = std::max(w, ImGui::CalcTextSize(l, nullptr, true).x);
  return ImGui::Button(label, ImVec2(w + 2 * ImGui::GetStyle().FramePadding.x, 0));
}

std::string count_of(size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string activity_line(const Snapshot& s) {
  return std::string(activity_name(s.activity)) +
         (s.algo ? std::string(" · ") + name_of(*s.algo) : "") +
         (s.model_is_run && !s.has_trainer ? ", trained here" : "");
}

std::string branch_caption(const EpisodeRecord& ep) {
  if (!ep.branch_of) return "";
  return "branch of #" + std::to_string(ep.branch_of) + " at step " +
         std::to_string(ep.branch_step) + (ep.branch_edited ? ", from the edited placement" : "") +
         " · ";
}

std::string step_text(const EpisodeRecord& ep, int step) {
  std::string t = "step " + std::to_string(step);
  if (ep.branch_of && ep.branch_edited)
    t +=
        " (" + std::to_string(ep.branch_step + step) + " of #" + std::to_string(ep.branch_of) + ")";
  return t;
}

void App::say(const std::string& text, bool error) {
  message_ = text;
  message_error_ = error;
  message_over_ = snap_ ? snap_->status : std::string();
  message_context_.reset();  // taken at the next frame, with what the command changed
}

MessageContext App::context() const {
  MessageContext c;
  c.tab = controls_.tab;
  c.replay = replay_.record ? replay_.record->id : 0;
  // A step the user scrubbed to, not one Play or a recording moves on to.
  c.replay_step = replay_.playing || capture_.video ? -1 : replay_.step;
  c.placing = placement_.on;
  c.pose = placement_.pose;
  c.pushing = push_.part;
  return c;
}

void App::remember(const std::string& name) {
  rects_[name] = {ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
}

const EpisodeRecord* App::shown(const Snapshot& s, int& step) const {
  if (replay_.record) {
    step = std::clamp(replay_.step, 0, int(replay_.record->frames.size()) - 1);
    return replay_.record.get();
  }
  step = int(s.live.frames.size()) - 1;
  return &s.live;
}

void App::pause_or_resume(const Snapshot& s) {
  if (s.activity == Activity::Training || s.activity == Activity::Watching)
    act([](PendingCommands& c) { c.pause = true; });
  else
    act([](PendingCommands& c) { c.resume = true; });
}

void App::save_model() {
  const std::string p = controls_.save_path;
  if (p.empty()) {
    say("give a directory to save the model in", true);
    return;
  }
  act([p](PendingCommands& c) { c.save_model = p; });
}

void App::take_wheel(int robot) {
  wheel_.sent = {};
  act([robot](PendingCommands& c) {
    c.wheel = robot;
    c.wheel_input = WheelInput{};
  });
}

void App::wheel_input(const Snapshot& s, bool typing) {
  if (s.wheel < 0) {
    wheel_.sent = wheel_.chord = {};
    return;
  }
  const ImGuiIO& io = ImGui::GetIO();
  // The keys drive the live episode: not a replay or a placement on screen, nor Ctrl+S.
  const bool driving = !replay_.record && !placement_.on && !typing;
  WheelInput in;
  if (driving && !io.KeyCtrl) in = keyboard_wheel([](int k) { return ImGui::IsKeyDown(k); });
  if (driving && wheel_.gamepad) in = either(in, gamepad_wheel(*wheel_.gamepad));
  const bool paused_live = s.activity == Activity::Paused && !s.live.frames.empty() &&
                           s.live.outcome == Outcome::Running;
  if (paused_live && driving) {
    // Paused: a press drives one step, when its keys are let go, with every
    // direction held since it began (a chord whose keys went down one poll
    // apart is one step).
    if (in != WheelInput{}) {
      wheel_.chord = either(wheel_.chord, in);
      return;
    }
    if (wheel_.chord != WheelInput{}) {
      const WheelInput step = wheel_.chord;
      act([step](PendingCommands& c) {
        c.wheel_step = step;
        c.single_step = true;
      });
      wheel_.chord = {};
    }
  } else {
    wheel_.chord = {};
  }
  if (in != wheel_.sent) {
    session_.command([in](PendingCommands& c) { c.wheel_input = in; });
    wheel_.sent = in;
  }
}

void App::keyboard(const Snapshot& s) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.KeyCtrl && ImGui::IsKeyPressed('Q', false)) quit_ = true;
  if (io.KeyCtrl && ImGui::IsKeyPressed('S', false)) save_model();
  // Ctrl + and Ctrl − step the UI scale (Ctrl 0: 100 %), also where the
  // toolbar's menu is off screen. GLFW's key codes: '=' (and Shift '=', '+'),
  // '-', the keypad's + and −.
  if (io.KeyCtrl) {
    const bool up = ImGui::IsKeyPressed('=', false) || ImGui::IsKeyPressed(334, false);
    const bool down = ImGui::IsKeyPressed('-', false) || ImGui::IsKeyPressed(333, false);
    if (up) ui_scale_ = std::min(ui_scale_ + 1, kUiScaleCount - 1);
    if (down) ui_scale_ = std::max(ui_scale_ - 1, 0);
    if (ImGui::IsKeyPressed('0', false)) ui_scale_ = 0;
  }
  wheel_input(s, io.WantTextInput);
  if (io.WantTextInput) return;  // typing in a field: the keys are the field's
  // 1 / 2: take the wheel of that robot; the same key again gives it back.
  for (int r = 0; r < 2; ++r)
    if (!io.KeyCtrl && ImGui::IsKeyPressed('1' + r, false)) take_wheel(s.wheel == r ? -1 : r);
  // While a robot is driven the arrow keys are its wheel, not Step.
  const bool arrows_drive = s.wheel >= 0 && !replay_.record && !placement_.on;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false)) pause_or_resume(s);
  if (!arrows_drive && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow), true)) {
    if (replay_.record)
      replay_.step = std::min(replay_.step + 1, int(replay_.record->frames.size()) - 1),
      replay_.playing = false;
    else
      act([](PendingCommands& c) { c.single_step = true; });
  }
  if (replay_.record && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow), true))
    replay_.step = std::max(0, replay_.step - 1), replay_.playing = false;
  if (!io.KeyCtrl && (ImGui::IsKeyPressed('F', false) || ImGui::IsKeyPressed('f', false)))
    view_.toggle_fit();
}

void ReplayState::advance(double seconds, double control_period, bool recording) {
  if (!record) playing = false;
  if (!playing) {
    clock = 0;
    return;
  }
  const int last = int(record->frames.size()) - 1;
  if (recording) {
    ++step;
  } else {
    clock += seconds;
    const int steps = int(std::floor(clock / control_period));
    clock -= steps * control_period;
    step += steps;
  }
  if (step >= last) step = last, playing = false;
}

void App::requests(const Snapshot& s) {
  // The placed start's Q-values, when it or the model changed.
  if (placement_.on && (s.has_policy || s.has_trainer)) {
    const bool same = placement_.probed && *placement_.probed == placement_.pose &&
                      placement_.probed_model == s.model_version;
    if (!same) {
      const InitialCondition ic = placement_.pose;
      session_.command([ic](PendingCommands& c) { c.probe = ic; });
      placement_.probed = placement_.pose;
      placement_.probed_model = s.model_version;
    }
  }
  // The value map for the pose on screen.
  ValueMapRequest want;
  want.kind = view_.overlay;
  if (view_.overlay != MapKind::None) {
    if (placement_.on) {
      want.phi = placement_.pose.phi, want.theta1 = placement_.pose.theta1,
      want.theta2 = placement_.pose.theta2;
    } else {
      int step = 0;
      const EpisodeRecord* ep = shown(s, step);
      if (ep && step >= 0 && step < int(ep->frames.size())) {
        const Frame& f = ep->frames[size_t(step)];
        want.phi = f.rod.theta, want.theta1 = f.robots[0].theta, want.theta2 = f.robots[1].theta;
      }
    }
  }
  const bool have =
      s.value_map && s.value_map->request == want && s.value_map->model == s.model_version;
  // While calm a map of the kind shown waits out kCalmMapPeriod before the
  // next one is asked for (a new kind, or none shown yet, is asked at once).
  const bool shown_kind = s.value_map && s.value_map->request.kind == want.kind;
  const bool wait_calm = shown_kind && calm() && steady_seconds() - map_asked_at_ < kCalmMapPeriod;
  if (!have && !wait_calm && (view_.overlay != MapKind::None || s.value_map)) {
    session_.command([want](PendingCommands& c) { c.value_map = want; });
    map_asked_at_ = steady_seconds();
  }
  // Version curves of the replayed episode.
  if (replay_.record && !plots_.chosen_versions.empty() && !s.versions.empty()) {
    const bool fresh = s.version_curves && s.version_curves->record == replay_.record->id &&
                       s.version_curves->versions == plots_.chosen_versions;
    if (!fresh &&
        plots_.versions_for != replay_.record->id * 1000003ULL + plots_.chosen_versions.size()) {
      VersionRequest r{replay_.record->id, plots_.chosen_versions};
      session_.command([r](PendingCommands& c) { c.version_curves = r; });
      plots_.versions_for = replay_.record->id * 1000003ULL + plots_.chosen_versions.size();
    }
  }
}

void App::frame() {
  snap_ = session_.snapshot();
  const Snapshot& s = *snap_;
  // The UI's message gives way once the session says something new, or once
  // the user has moved on from what it was about: another tab, another
  // replayed episode or step, a placement edited or dragged, a push.
  if (!message_.empty() && s.status != message_over_) message_.clear();
  if (!message_.empty()) {
    if (!message_context_)
      message_context_ = context();
    else if (!(*message_context_ == context()))
      message_.clear();
  }
  {
    const ImGuiIO& io = ImGui::GetIO();
    bool input = io.MouseDelta.x != 0 || io.MouseDelta.y != 0 || io.MouseWheel != 0 ||
                 io.MouseWheelH != 0 || io.InputQueueCharacters.Size > 0;
    for (bool d : io.MouseDown) input = input || d;
    for (bool d : io.KeysDown) input = input || d;
    if (input) last_input_ = steady_seconds();
  }
  ImGui::PushFont(font_for_scale(ui_scale_));
  keyboard(s);
  replay_.advance(ImGui::GetIO().DeltaTime, config_.task.control_period, capture_.video != nullptr);
  requests(s);
  const ImGuiIO& io = ImGui::GetIO();
  const ImVec2 size = io.DisplaySize;
  const float scale = kUiScales[ui_scale_];
  const float right_w = std::floor(std::max(400.f * scale, 0.31f * size.x));
  const float scene_h = std::floor(0.56f * size.y);
  // No window backgrounds: the frame is cleared to the window colour and
  // every panel paints its own area, so each pixel is filled about once
  // (software GL pays for every covered pixel).
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                 ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoTitleBar;
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(size.x - right_w, scene_h));
  ImGui::Begin("Scene", nullptr,
               fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  draw_toolbar(s);
  draw_scene(s);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(0, scene_h));
  ImGui::SetNextWindowSize(ImVec2(size.x - right_w, size.y - scene_h));
  ImGui::Begin("Plots", nullptr,
               fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  draw_plots(s);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(size.x - right_w, 0));
  ImGui::SetNextWindowSize(ImVec2(right_w, size.y));
  ImGui::Begin("Controls", nullptr, fixed | ImGuiWindowFlags_NoScrollbar);
  draw_controls(s);
  ImGui::End();
  ImGui::PopFont();

  // A recording takes a frame whenever what the scene shows moved on.
  // Recording what is watched, the episode waits for the video: one step
  // past the one on screen, so that a slow frame (a loaded machine) skips no
  // step; frames are taken once the gate holds (the steps before it are
  // those taken before the recording began). The gate lifts when the
  // recording stops or a replay is shown.
  const bool gate = capture_.video && !replay_.record && s.activity == Activity::Watching;
  if (gate && s.watch_gate != s.watch_steps + 1) {
    const uint64_t g = s.watch_steps + 1;
    session_.command([g](PendingCommands& c) { c.watch_gate = g; });
  } else if (!gate && s.watch_gate) {
    session_.command([](PendingCommands& c) { c.watch_gate = uint64_t(0); });
  }
  if (capture_.video && (!gate || (s.watch_gate && s.watch_steps <= s.watch_gate))) {
    int step = 0;
    const EpisodeRecord* ep = shown(s, step);
    const uint64_t key =
        (ep ? ep->id * 4096 + uint64_t(ep->frames.size()) : 0) * 8192 + uint64_t(std::max(0, step));
    capture_.frame_changed = key != capture_.recorded_key;
    capture_.recorded_key = key;
  }
}

bool App::wants_pixels() const {
  return capture_.screenshot_pending || (capture_.video && capture_.frame_changed);
}

void App::take_pixels(const std::vector<uint8_t>& rgba, int width, int height) {
  if (capture_.screenshot_pending) {
    capture_.screenshot_pending = false;
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
    const std::string path =
        (fs::path(options_.output_dir) / ("rodcarry-" + std::string(stamp) + ".png")).string();
    try {
      write_png(path, width, height, rgba);
      say("screenshot: " + path);
    } catch (const std::exception& e) {
      say(std::string("screenshot not written: ") + e.what(), true);
    }
  }
  if (capture_.video && capture_.frame_changed) {
    capture_.frame_changed = false;
    try {
      capture_.video->add(rgba);
    } catch (const std::exception& e) {
      say(std::string("recording stopped: ") + e.what(), true);
      capture_.video.reset();
    }
  }
}

void App::start_recording() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string path =
      (fs::path(options_.output_dir) / ("rodcarry-" + std::string(stamp) + ".mp4")).string();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  try {
    capture_.video = std::make_unique<VideoWriter>(path, int(size.x), int(size.y), 20);
    capture_.recorded_key = 0;
    say("recording " + path + " (a frame whenever the scene moves on, 20 frames/s)");
  } catch (const std::exception& e) {
    say(std::string("cannot record: ") + e.what(), true);
  }
}

void App::stop_recording() {
  if (!capture_.video) return;
  try {
    const int n = capture_.video->frames();
    capture_.video->finish();
    say("wrote " + capture_.video->path() + " (" + count_of(size_t(n), "frame") + ")");
  } catch (const std::exception& e) {
    say(std::string("recording failed: ") + e.what(), true);
  }
  capture_.video.reset();
}

}  // namespace rodcarry::ui
