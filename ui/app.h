#pragma once
// The desktop app's UI (docs/design.md §8), drawn with Dear ImGui each frame on the UI
// thread. It reads the Session's snapshot and sends it commands; it never
// touches the learner. The same App runs in a GLFW window and off-screen.
#include <imgui.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/session.h"
#include "core/sim/placement.h"
#include "core/sim/presets.h"
#include "ui/scene_view.h"

namespace rodcarry::ui {

struct AppOptions {
  std::string presets_file;  // the 9 shipped cases (empty: assets/presets/cases.toml)
  std::string user_presets = "presets.toml";  // where "save presets" writes
  Algo default_algo = Algo::Homogeneous;
  std::string model_dir;      // the model loaded at start (shown in the Load field)
};

class App {
 public:
  App(Session& session, const Config& config, AppOptions options);

  // Draws one frame (between ImGui::NewFrame and ImGui::Render).
  void frame();

  // Placement, for tests and the command line.
  void enter_placement(const InitialCondition& ic);
  bool placing() const { return placing_; }
  const InitialCondition& placement() const { return place_; }
  // The scene's world ↔ screen mapping of the last frame.
  const SceneTransform& scene_transform() const { return scene_tf_; }
  // Set when the user asked to quit (menu or Ctrl+Q).
  bool quit_requested() const { return quit_; }
  // The screenshot button asks for the next frame's pixels; the window (or
  // the headless loop) hands them over with take_pixels().
  bool wants_pixels() const { return !screenshot_path_.empty(); }
  void take_pixels(const std::vector<uint8_t>& rgba, int width, int height);

 private:
  void draw_scene(const Snapshot& s);
  void draw_controls(const Snapshot& s);
  void draw_plots(const Snapshot& s);
  void draw_action_q(const Snapshot& s, const EpisodeRecord& ep, int step);
  void scene_input(const ImVec2& min, const ImVec2& max);
  const EpisodeRecord* shown_episode(const Snapshot& s, int& step) const;

  Session& session_;
  Config config_;
  AppOptions options_;
  std::vector<Preset> cases_;
  std::string cases_error_;
  std::shared_ptr<const Snapshot> snap_;

  // Placement.
  bool placing_ = false;
  InitialCondition place_;
  Part dragging_ = Part::None;
  Vec2 drag_from_;
  InitialCondition drag_start_;
  std::string preset_name_ = "my start";
  std::string preset_message_;
  std::vector<Preset> user_presets_;

  // View.
  float zoom_ = 1.f;
  ImVec2 pan_{0, 0};
  SceneTransform scene_tf_;
  int replay_ = -1;       // index into recorded (-1: the live episode)
  int replay_step_ = 0;
  int algo_ = 0, speed_ = 1;
  char model_path_[512] = {};
  char save_path_[512] = {};
  char presets_path_[512] = {};
  bool quit_ = false;
  std::string screenshot_path_, screenshot_message_;
};

// The speeds the app offers: × real time, 0 = as fast as possible.
const std::vector<double>& app_speeds();

}  // namespace rodcarry::ui
