#include "ui/app.h"

#include <algorithm>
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
  static const std::vector<double> s = {1, 2, 5, 20, 0};
  return s;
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
  algo_ = int(options_.default_algo);
  ui_scale_ = std::clamp(options_.ui_scale, 0, kUiScaleCount - 1);
  overlay_ = options_.overlay;
  std::snprintf(model_path_, sizeof model_path_, "%s", options_.model_dir.c_str());
  std::snprintf(save_path_, sizeof save_path_, "%s", "my_model");
  std::snprintf(presets_path_, sizeof presets_path_, "%s", options_.user_presets.c_str());
  place_ = cases_.empty() ? perpendicular_start(0, 2, 0) : cases_.front().start;
  snap_ = session_.snapshot();
}

App::~App() = default;

void App::enter_placement(const InitialCondition& ic) {
  placing_ = true;
  place_ = ic;
  replay_.reset();
  right_tab_ = 1;  // the Placement tab, with its sliders and the reason a start is refused
}

void App::select_replay(uint64_t id) {
  for (const auto& r : snap_->recorded)
    if (r->id == id) {
      replay_ = r;
      replay_step_ = 0;
      replay_playing_ = false;
      placing_ = false;
      return;
    }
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

void App::say(const std::string& text, bool error) {
  message_ = text;
  message_error_ = error;
  message_over_ = snap_ ? snap_->status : std::string();
}

void App::remember(const std::string& name) {
  rects_[name] = {ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
}

const EpisodeRecord* App::shown(const Snapshot& s, int& step) const {
  if (replay_) {
    step = std::clamp(replay_step_, 0, int(replay_->frames.size()) - 1);
    return replay_.get();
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
  const std::string p = save_path_;
  if (p.empty()) {
    say("give a directory to save the model in", true);
    return;
  }
  act([p](PendingCommands& c) { c.save_model = p; });
}

void App::take_wheel(int robot) {
  wheel_sent_ = {};
  act([robot](PendingCommands& c) {
    c.wheel = robot;
    c.wheel_input = WheelInput{};
  });
}

void App::wheel_input(const Snapshot& s, bool typing) {
  if (s.wheel < 0) {
    wheel_sent_ = chord_ = {};
    return;
  }
  const ImGuiIO& io = ImGui::GetIO();
  // The keys drive the live episode: not a replay or a placement on screen, nor Ctrl+S.
  const bool driving = !replay_ && !placing_ && !typing;
  WheelInput in;
  if (driving && !io.KeyCtrl) in = keyboard_wheel([](int k) { return ImGui::IsKeyDown(k); });
  if (driving && gamepad_) in = either(in, gamepad_wheel(*gamepad_));
  const bool paused_live = s.activity == Activity::Paused && !s.live.frames.empty() &&
                           s.live.outcome == Outcome::Running;
  if (paused_live && driving) {
    // Paused: a press drives one step, when its keys are let go, with every
    // direction held since it began (a chord whose keys went down one poll
    // apart is one step).
    if (in != WheelInput{}) {
      chord_ = either(chord_, in);
      return;
    }
    if (chord_ != WheelInput{}) {
      const WheelInput step = chord_;
      act([step](PendingCommands& c) {
        c.wheel_step = step;
        c.single_step = true;
      });
      chord_ = {};
    }
  } else {
    chord_ = {};
  }
  if (in != wheel_sent_) {
    session_.command([in](PendingCommands& c) { c.wheel_input = in; });
    wheel_sent_ = in;
  }
}

void App::keyboard(const Snapshot& s) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.KeyCtrl && ImGui::IsKeyPressed('Q', false)) quit_ = true;
  if (io.KeyCtrl && ImGui::IsKeyPressed('S', false)) save_model();
  wheel_input(s, io.WantTextInput);
  if (io.WantTextInput) return;  // typing in a field: the keys are the field's
  // 1 / 2: take the wheel of that robot; the same key again gives it back.
  for (int r = 0; r < 2; ++r)
    if (!io.KeyCtrl && ImGui::IsKeyPressed('1' + r, false)) take_wheel(s.wheel == r ? -1 : r);
  // While a robot is driven the arrow keys are its wheel, not Step.
  const bool arrows_drive = s.wheel >= 0 && !replay_ && !placing_;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false)) pause_or_resume(s);
  if (!arrows_drive && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow), true)) {
    if (replay_)
      replay_step_ = std::min(replay_step_ + 1, int(replay_->frames.size()) - 1),
      replay_playing_ = false;
    else
      act([](PendingCommands& c) { c.single_step = true; });
  }
  if (replay_ && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow), true))
    replay_step_ = std::max(0, replay_step_ - 1), replay_playing_ = false;
  if (!io.KeyCtrl && (ImGui::IsKeyPressed('F', false) || ImGui::IsKeyPressed('f', false)))
    zoom_ = 1.f, pan_ = ImVec2(0, 0);
}

void App::advance_replay(float seconds) {
  if (!replay_) replay_playing_ = false;
  if (!replay_playing_) {
    replay_clock_ = 0;
    return;
  }
  const int last = int(replay_->frames.size()) - 1;
  if (video_) {
    ++replay_step_;
  } else {
    replay_clock_ += double(seconds);
    const double period = config_.task.control_period;
    const int steps = int(std::floor(replay_clock_ / period));
    replay_clock_ -= steps * period;
    replay_step_ += steps;
  }
  if (replay_step_ >= last) replay_step_ = last, replay_playing_ = false;
}

void App::requests(const Snapshot& s) {
  // The placed start's Q-values, when it or the model changed.
  if (placing_ && (s.has_policy || s.has_trainer)) {
    const bool same = probed_ && *probed_ == place_ && probed_model_ == s.model_version;
    if (!same) {
      const InitialCondition ic = place_;
      session_.command([ic](PendingCommands& c) { c.probe = ic; });
      probed_ = place_;
      probed_model_ = s.model_version;
    }
  }
  // The value map for the pose on screen.
  ValueMapRequest want;
  want.kind = overlay_;
  if (overlay_ != MapKind::None) {
    if (placing_) {
      want.phi = place_.phi, want.theta1 = place_.theta1, want.theta2 = place_.theta2;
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
  if (!have && (overlay_ != MapKind::None || s.value_map))
    session_.command([want](PendingCommands& c) { c.value_map = want; });
  // Version curves of the replayed episode.
  if (replay_ && !chosen_versions_.empty() && !s.versions.empty()) {
    const bool fresh = s.version_curves && s.version_curves->record == replay_->id &&
                       s.version_curves->versions == chosen_versions_;
    if (!fresh && versions_for_ != replay_->id * 1000003ULL + chosen_versions_.size()) {
      VersionRequest r{replay_->id, chosen_versions_};
      session_.command([r](PendingCommands& c) { c.version_curves = r; });
      versions_for_ = replay_->id * 1000003ULL + chosen_versions_.size();
    }
  }
}

void App::frame() {
  snap_ = session_.snapshot();
  const Snapshot& s = *snap_;
  // The UI's message gives way once the session says something new.
  if (!message_.empty() && s.status != message_over_) message_.clear();
  ImGui::PushFont(font_for_scale(ui_scale_));
  keyboard(s);
  advance_replay(ImGui::GetIO().DeltaTime);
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
  if (video_) {
    int step = 0;
    const EpisodeRecord* ep = shown(s, step);
    const uint64_t key =
        (ep ? ep->id * 4096 + uint64_t(ep->frames.size()) : 0) * 8192 + uint64_t(std::max(0, step));
    frame_changed_ = key != recorded_key_;
    recorded_key_ = key;
  }
}

bool App::wants_pixels() const { return screenshot_pending_ || (video_ && frame_changed_); }

void App::take_pixels(const std::vector<uint8_t>& rgba, int width, int height) {
  if (screenshot_pending_) {
    screenshot_pending_ = false;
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
  if (video_ && frame_changed_) {
    frame_changed_ = false;
    try {
      video_->add(rgba);
    } catch (const std::exception& e) {
      say(std::string("recording stopped: ") + e.what(), true);
      video_.reset();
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
    video_ = std::make_unique<VideoWriter>(path, int(size.x), int(size.y), 20);
    recorded_key_ = 0;
    say("recording " + path + " (a frame whenever the scene moves on, 20 frames/s)");
  } catch (const std::exception& e) {
    say(std::string("cannot record: ") + e.what(), true);
  }
}

void App::stop_recording() {
  if (!video_) return;
  try {
    const int n = video_->frames();
    video_->finish();
    say("wrote " + video_->path() + " (" + count_of(size_t(n), "frame") + ")");
  } catch (const std::exception& e) {
    say(std::string("recording failed: ") + e.what(), true);
  }
  video_.reset();
}

}  // namespace rodcarry::ui
