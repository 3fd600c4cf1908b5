#pragma once
// The desktop app's UI (docs/app.md), drawn with Dear ImGui each frame on the
// UI thread. It reads the Session's snapshot and sends it commands; it never
// touches the learner. The same App runs in a GLFW window and off-screen.
// Panels, one file each: scene_panel.cpp (the room, placement, pushes,
// overlays), plots_panel.cpp (episode Q and ΔQ, training curves, runs,
// model versions), controls_panel.cpp (the tabs on the right), q_panel.cpp
// (Q-values now).
#include <imgui.h>

#include <array>
#include <deque>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/learn/session.h"
#include "core/sim/placement.h"
#include "core/sim/presets.h"
#include "core/sim/progress.h"
#include "ui/plot.h"
#include "ui/scene_view.h"
#include "ui/wheel_input.h"

namespace rodcarry::ui {

class VideoWriter;

// Where a widget was drawn (screen pixels).
struct WidgetRect {
  ImVec2 min, max;
};

// A button as wide as the widest of the labels it takes in turn (Pause and
// Resume, say), so that a change of label moves nothing beside it.
bool steady_button(const char* label, std::initializer_list<const char*> labels);

// "1 preset", "3 presets": a count and its noun, plural unless one.
std::string count_of(size_t n, const std::string& noun);
// "watching · homogeneous", and ", trained here" for the model of a run trained in the app.
std::string activity_line(const Snapshot& s);

struct AppOptions {
  std::string presets_file;  // the 9 shipped cases (empty: assets/presets/cases.toml)
  std::string cases_heading = "shipped cases:";  // above the case buttons
  std::string user_presets = "presets.toml";     // where "Add placement to file" writes
  Algo default_algo = Algo::Homogeneous;
  std::string model_dir;            // the model loaded at start (shown in the Load field)
  std::string output_dir = ".";     // where screenshots and recordings go
  int ui_scale = 0;                 // index into kUiScales
  MapKind overlay = MapKind::None;  // the scene's overlay at start (bench gui shows a value map)
};

// A run (or a sweep's group of runs) whose training curve is overlaid.
struct LoadedRun {
  std::string name, path;
  std::vector<std::vector<EpisodeRow>> runs;  // one per run directory (a sweep config: its seeds)
  ImU32 color = 0;
};

class App {
 public:
  App(Session& session, const Config& config, AppOptions options);
  ~App();

  // Draws one frame (between ImGui::NewFrame and ImGui::Render).
  void frame();

  // Placement, for tests and the command line.
  void enter_placement(const InitialCondition& ic);
  bool placing() const { return placing_; }
  const InitialCondition& placement() const { return place_; }
  // The scene's world ↔ screen mapping of the last frame.
  const SceneTransform& scene_transform() const { return scene_tf_; }
  // Set when the user asked to quit (Ctrl+Q).
  bool quit_requested() const { return quit_; }
  // The screenshot button and a recording ask for this frame's pixels; the
  // window (or the headless loop) hands them over with take_pixels().
  bool wants_pixels() const;
  void take_pixels(const std::vector<uint8_t>& rgba, int width, int height);

  // For tests: where each named widget was drawn last frame, the plots'
  // layouts, the replayed record.
  const std::map<std::string, WidgetRect>& widget_rects() const { return rects_; }
  const PlotLayout& episode_plot() const { return episode_plot_; }
  const PlotLayout& delta_q_plot() const { return dq_plot_; }
  const PlotLayout& curves_plot() const { return curves_plot_; }  // the plot under the curve tabs
  void choose_curve(int i) { curve_ = i; }  // the curve menu: reward, success, ΔQ, TD loss, ε
  uint64_t replayed_record() const { return replay_ ? replay_->id : 0; }
  const EpisodeRecord* replayed() const { return replay_.get(); }
  int replay_step() const { return replay_step_; }
  bool replay_playing() const { return replay_playing_; }
  void select_replay(uint64_t id);
  void add_runs(
      const std::string& path);  // a run directory or a sweep directory (throws InputError)
  const std::vector<LoadedRun>& loaded_runs() const { return loaded_; }
  const std::string& message() const { return message_; }
  // The gamepad the window found connected this frame (none: nullopt).
  void set_gamepad(const std::optional<GamepadState>& g) { gamepad_ = g; }

 private:
  // Panels (their own files).
  void draw_toolbar(const Snapshot& s);
  void draw_scene(const Snapshot& s);
  void scene_input(const Snapshot& s, const ImVec2& min, const ImVec2& max);
  void draw_value_map(ImDrawList* dl, const Snapshot& s, const ImVec2& min, const ImVec2& max);
  void draw_plots(const Snapshot& s);
  void draw_episode_plots(const Snapshot& s, ImVec2 min, ImVec2 max);
  void draw_training_curves(const Snapshot& s, ImVec2 min, ImVec2 max);
  void draw_runs_plot(ImVec2 min, ImVec2 max);
  void draw_versions_plot(const Snapshot& s, ImVec2 min, ImVec2 max);
  void draw_controls(const Snapshot& s);
  void draw_training_tab(const Snapshot& s);
  void draw_placement_tab(const Snapshot& s);
  void draw_replay_tab(const Snapshot& s);
  void draw_model_tab(const Snapshot& s);
  void draw_runs_tab();
  void draw_q_panel(const Snapshot& s, float height);
  void keyboard(const Snapshot& s);
  // The wheel (docs/app.md, "Take the wheel"): the directions held, sent to
  // the session; paused, a direction pressed drives one step.
  void wheel_input(const Snapshot& s, bool typing);
  void take_wheel(int robot);
  void requests(const Snapshot& s);        // probes, value maps, version curves the frame needs
  void remember(const std::string& name);  // the last item's rectangle, under `name`

  // The episode the scene and plots show, and its step.
  const EpisodeRecord* shown(const Snapshot& s, int& step) const;
  void pause_or_resume(const Snapshot& s);
  void save_model();
  // A command the user gave (a click, a key): the UI's own message gives way
  // to what the session says next. Continuous requests (probes, value maps,
  // pulls) go to session_.command directly and keep the message.
  template <class F>
  void act(F&& edit) {
    message_.clear();
    session_.command(std::forward<F>(edit));
  }
  // The UI's own message, shown in the status box until the session's status
  // changes or the user gives a command; in red when it is an error.
  void say(const std::string& text, bool error = false);
  void start_recording();
  void stop_recording();

  Session& session_;
  Config config_;
  AppOptions options_;
  std::vector<Preset> cases_;
  std::string cases_error_;
  std::shared_ptr<const Snapshot> snap_;
  std::map<std::string, WidgetRect> rects_;
  std::string message_;  // the UI's own last message (screenshots, presets, runs)
  bool message_error_ = false;
  std::string message_over_;  // the session's status (snap_'s) when message_ was said

  // Placement.
  bool placing_ = false;
  InitialCondition place_;
  Part dragging_ = Part::None;
  Vec2 drag_from_;
  InitialCondition drag_start_;
  std::vector<Preset> user_presets_;
  std::string user_presets_file_;  // the file they were loaded from
  std::optional<InitialCondition> probed_;
  uint64_t probed_model_ = 0;

  // Pushing a body of the running episode.
  int pushing_ = -1;  // part, -1: none
  Vec2 push_anchor_;  // the grabbed point in the body's frame
  Vec2 push_target_;  // the mouse, world

  // View.
  float zoom_ = 1.f;
  ImVec2 pan_{0, 0};
  SceneTransform scene_tf_;
  MapKind overlay_ = MapKind::None;
  int ui_scale_ = 0;
  std::shared_ptr<const EpisodeRecord> replay_;  // pinned: it stays while training adds newer ones
  // The replay list's rows, held still while the mouse is over the list.
  std::deque<std::shared_ptr<const EpisodeRecord>> replay_rows_;
  bool replay_list_hovered_ = false;
  int replay_step_ = 0;
  // Play: the replayed episode runs on by itself, at real time (a step per
  // control period), or a step per frame while recording, so that the video
  // (20 frames/s) holds every step and plays at real time.
  bool replay_playing_ = false;
  double replay_clock_ = 0;
  void advance_replay(float seconds);
  int right_tab_ = 0, plot_tab_ = 0, curve_ = 1;
  bool x_interactions_ = true;
  int smooth_ = 0;
  std::vector<LoadedRun> loaded_;
  std::vector<int> chosen_versions_;
  uint64_t versions_for_ = 0;
  PlotLayout episode_plot_, dq_plot_, curves_plot_;
  int algo_ = 0, speed_ = 1;
  bool confirm_reset_ = false, edit_branch_ = false;
  char model_path_[512] = {}, save_path_[512] = {}, presets_path_[512] = {}, runs_path_[512] = {},
       versions_path_[512] = {};
  bool quit_ = false;

  // The wheel.
  std::optional<GamepadState> gamepad_;
  WheelInput wheel_sent_;
  WheelInput chord_;  // paused: the directions pressed since the last driven step

  // Screenshot and recording.
  bool screenshot_pending_ = false;
  std::unique_ptr<VideoWriter> video_;
  uint64_t recorded_key_ = 0;
  bool frame_changed_ = false;
};

// The speeds the app offers: × real time, 0 = as fast as possible.
const std::vector<double>& app_speeds();

}  // namespace rodcarry::ui
