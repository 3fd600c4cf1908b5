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
#include <cmath>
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
// "branch of #12 at step 40 · " (", from the edited placement" for one begun at
// rest) for a branch, else empty: what the scene's caption leads with.
std::string branch_caption(const EpisodeRecord& ep);
// "step 39", and for a branch begun at rest from an edited placement the
// original's step it stands beside: "step 39 (88 of #3)".
std::string step_text(const EpisodeRecord& ep, int step);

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

// What the training curves are plotted against: interactions (at each
// episode's end), the episode's number, or minutes of training (the run's
// clock, progress.csv's wall_time).
enum class XAxis { Interactions, Episodes, Minutes };

// A History field as a plot series of at most ~1 point per pixel column of
// `width_px`: all points while they fit twice over, else each column's mean
// as the line and its min and max as the band (lo, hi), so the cost is the
// same at episode 10 and 500,000, and episodes of members interleaved in a
// column average rather than zig-zag. With `smooth` > 1 the line is smoothed
// over about that many episodes, and there is no band.
Series history_series(const History& h, HistoryField f, float width_px, XAxis x, int smooth);

// The episode plots' lines: Q (an original's dashed first, then robot 1, robot
// 2, and the driven band's legend entry) and ΔQ (|Q1 − Q2| and its running
// mean; none for one controller). An edited branch's lines begin with
// `offset` = its branch step of gaps, so that they lie on the original's
// steps; `steps` is the length of its lines.
struct EpisodeCurves {
  std::vector<Series> q, dq;
  int offset = 0;
  size_t steps = 0;
};
EpisodeCurves episode_curves(const EpisodeRecord* ep, const EpisodeRecord* original);

// The hover text of the episode plots at `step`: the step, then each named
// series' value there ("robot 1 max Q: 401.3").
std::string episode_values_text(const std::vector<Series>& q, const std::vector<Series>& dq,
                                int step);

// A curve's value after each row of a run's progress.csv.
std::vector<float> run_curve(const std::vector<EpisodeRow>& rows, HistoryField f);
// A loaded run's curve on `points` points of a common grid (interactions,
// episodes or minutes): each point the mean of the episodes since the one before, or,
// with `smooth` > 1, the centred mean of `smooth` episodes about its
// episode, exactly (not of samples); a group of runs gives their median
// and quartiles (lo, hi).
Series run_overlay_series(const LoadedRun& run, HistoryField field, XAxis x, int smooth,
                          int points);
// The hover text of the curves plot at x (in the plot's x units): the x,
// then each series' value at its point nearest x ("run A: 0.912").
std::string curve_values_text(const std::vector<Series>& series, float x, XAxis axis);

// The state each panel keeps between frames, one struct per panel (the
// panels' drawing is App's, in the files named above, since the scene, the
// plots and the tabs show one another's state: the replayed step, the
// placement). App holds one of each.

// The Placement tab and the scene's drags of the placed start.
struct PlacementState {
  bool on = false;        // placing the robots by hand
  InitialCondition pose;  // the placed start
  Part dragging = Part::None;
  Vec2 drag_from;
  InitialCondition drag_start;
  std::vector<Preset> user_presets;
  std::string user_presets_file;           // the file they were loaded from
  std::optional<InitialCondition> probed;  // the start whose Q-values were last asked for
  uint64_t probed_model = 0;
  // The placement edits a replayed step's pose (Branch here, "edit the
  // placement first"): Run sends it as that branch, drawn beside its original.
  std::optional<BranchRequest> branch;
};

// Pushing a body of the running episode with the mouse.
struct PushState {
  int part = -1;  // the body held, -1: none
  Vec2 anchor;    // the grabbed point in the body's frame
  Vec2 target;    // the mouse, world
};

// The scene's camera. Following (the default), the scale shows a robot disc
// kFollowRobotPx across (or the whole room where that is larger) and the view
// moves as little as keeps the assembly on screen, never past the room and its
// floor; it holds still while a body is dragged. A wheel zoom or a drag of the
// view hands the camera to the user (zoom and pan about the whole-room fit);
// Fit view (F) shows the whole room.
constexpr float kFollowRobotPx = 26.f;
struct SceneViewState {
  bool follow = true;
  Vec2 centre{0, 0};     // following: the world point at the view's centre
  bool centred = false;  // following: `centre` has been set from an assembly
  float zoom = 1.f;
  ImVec2 pan{0, 0};
  SceneTransform fit;  // this frame's whole-room fit, and the middle of its area
  ImVec2 mid{0, 0};
  SceneTransform transform;
  MapKind overlay = MapKind::None;
  // The user takes the camera: zoom and pan that keep the view on screen now.
  void take_camera();
  // The whole room.
  void fit_room() { follow = false, zoom = 1.f, pan = ImVec2(0, 0); }
  bool whole_room() const { return !follow && zoom == 1.f && pan.x == 0 && pan.y == 0; }
  // F: the whole room, and from the whole room back to following.
  void toggle_fit() {
    if (whole_room())
      follow = true, centred = false;
    else
      fit_room();
  }
};

// The Replay tab: the episode replayed and where.
struct ReplayState {
  std::shared_ptr<const EpisodeRecord> record;  // held: it stays while training adds newer ones
  // Which episodes the list shows: the last finished, every watched one that
  // failed (the session keeps them), or those the user pinned (kept here for
  // the session's life).
  enum class List { Recent, Failures, Pinned } list = List::Recent;
  std::vector<std::shared_ptr<const EpisodeRecord>> pinned;
  bool is_pinned(uint64_t id) const;
  // The replay list's rows, held still while the mouse is on the Replay tab.
  std::deque<std::shared_ptr<const EpisodeRecord>> rows;
  List rows_of = List::Recent;  // the list `rows` were taken from
  size_t waiting = 0;           // newer episodes the held rows leave out (said under the list)
  int step = 0;
  // Play: the replayed episode runs on by itself, at real time (a step per
  // control period), or a step per frame while recording, so that the video
  // (20 frames/s) holds every step and plays at real time.
  bool playing = false;
  double clock = 0;
  // Play: the step moves on by `seconds` of real time (a step per frame when
  // `recording`), and stops at the episode's last.
  void advance(double seconds, double control_period, bool recording);
};

// The plots under the scene: the tab, the curve and its axis and smoothing,
// the runs overlaid, the model versions chosen, and the last frame's layouts.
struct PlotsState {
  int tab = 0, curve = 1;
  XAxis x_axis = XAxis::Interactions;
  int smooth = 0;
  // A panel too narrow for the two side by side (a large UI scale in a small
  // window) shows one at a time: 0 the episode's Q, 1 its ΔQ, 2 the curves.
  int compact_view = 0;
  std::vector<LoadedRun> loaded;
  std::vector<int> chosen_versions;
  uint64_t versions_for = 0;
  PlotLayout episode, delta_q, curves;
  float curve_cursor = NAN;  // the screen x of the curves' hover line last frame (NaN: none)
};

// The tabs on the right: which is open, the choices and the text fields.
struct ControlsState {
  int tab = 0, algo = 0, speed = 1;
  bool confirm_reset = false, edit_branch = false;
  char model_path[512] = {}, save_path[512] = {}, presets_path[512] = {}, runs_path[512] = {},
       versions_path[512] = {};
};

// The wheel: the gamepad found this frame and the directions sent.
struct WheelState {
  std::optional<GamepadState> gamepad;
  WheelInput sent;
  WheelInput chord;  // paused: the directions pressed since the last driven step
};

// Screenshots and recording.
struct CaptureState {
  bool screenshot_pending = false;
  std::unique_ptr<VideoWriter> video;
  uint64_t recorded_key = 0;
  bool frame_changed = false;
};

// What the UI's own message speaks of (App::say): the tab, the replayed
// episode and step, the placement and a push as they were when it was said.
struct MessageContext {
  int tab = 0;
  uint64_t replay = 0;
  int replay_step = 0;
  bool placing = false;
  InitialCondition pose;
  int pushing = -1;
  bool operator==(const MessageContext& o) const {
    return tab == o.tab && replay == o.replay && replay_step == o.replay_step &&
           placing == o.placing && pose == o.pose && pushing == o.pushing;
  }
};

class App {
 public:
  App(Session& session, const Config& config, AppOptions options);
  ~App();

  // Draws one frame (between ImGui::NewFrame and ImGui::Render).
  void frame();

  // Placement, for tests and the command line.
  void enter_placement(const InitialCondition& ic);
  bool placing() const { return placement_.on; }
  const InitialCondition& placement() const { return placement_.pose; }
  // The scene's world ↔ screen mapping of the last frame.
  const SceneTransform& scene_transform() const { return view_.transform; }
  bool following() const { return view_.follow; }
  // The UI scale now (an index into kUiScales; Ctrl + / Ctrl − step it).
  int ui_scale() const { return ui_scale_; }
  // Training runs and nobody acts: no mouse, key or wheel input for
  // kCalmAfter seconds, no drag, pull, wheel driving, replay playing or
  // recording. The window then draws fewer frames (frame_period), leaving the
  // cores to the learner; the next input draws at full rate again.
  static constexpr double kCalmAfter = 1.0;
  bool calm() const;
  // While calm, the value map shown follows the live episode at most once
  // this many seconds (otherwise up to four times a second): a 64 × 64 map
  // costs the learner thread tens of milliseconds (34 ms for the shipped
  // homogeneous model's four networks).
  static constexpr double kCalmMapPeriod = 1.0;
  // Set when the user asked to quit (Ctrl+Q).
  bool quit_requested() const { return quit_; }
  // The screenshot button and a recording ask for this frame's pixels; the
  // window (or the headless loop) hands them over with take_pixels().
  bool wants_pixels() const;
  void take_pixels(const std::vector<uint8_t>& rgba, int width, int height);

  // For tests: where each named widget was drawn last frame, the plots'
  // layouts, the replayed record.
  const std::map<std::string, WidgetRect>& widget_rects() const { return rects_; }
  const PlotLayout& episode_plot() const { return plots_.episode; }
  const PlotLayout& delta_q_plot() const { return plots_.delta_q; }
  const PlotLayout& curves_plot() const { return plots_.curves; }  // the plot under the curve tabs
  float curve_cursor() const { return plots_.curve_cursor; }
  void choose_curve(int i) { plots_.curve = i; }  // the curve menu: reward, success, ΔQ, TD loss, ε
  uint64_t replayed_record() const { return replay_.record ? replay_.record->id : 0; }
  const EpisodeRecord* replayed() const { return replay_.record.get(); }
  int replay_step() const { return replay_.step; }
  const std::deque<std::shared_ptr<const EpisodeRecord>>& replay_rows() const {
    return replay_.rows;
  }
  size_t replay_waiting() const { return replay_.waiting; }
  // The snapshot the last frame drew.
  const std::shared_ptr<const Snapshot>& snapshot() const { return snap_; }
  bool replay_playing() const { return replay_.playing; }
  void select_replay(uint64_t id);
  // Moves the replay to a step (clamped to the record's), as the slider does.
  void seek_replay(int step);
  // What the scene's caption said last frame.
  const std::string& scene_caption() const { return caption_; }
  void add_runs(
      const std::string& path);  // a run directory or a sweep directory (throws InputError)
  const std::vector<LoadedRun>& loaded_runs() const { return plots_.loaded; }
  const std::string& message() const { return message_; }
  // The gamepad the window found connected this frame (none: nullopt).
  void set_gamepad(const std::optional<GamepadState>& g) { wheel_.gamepad = g; }

 private:
  // Panels (their own files).
  void draw_toolbar(const Snapshot& s);
  void draw_scene(const Snapshot& s);
  void scene_input(const Snapshot& s, const ImVec2& min, const ImVec2& max);
  void draw_value_map(ImDrawList* dl, const Snapshot& s, const ImVec2& min, const ImVec2& max);
  void draw_plots(const Snapshot& s);
  void draw_episode_plots(const Snapshot& s, ImVec2 min, ImVec2 max, int only = 0);
  void draw_training_curves(const Snapshot& s, ImVec2 min, ImVec2 max);
  void draw_runs_plot(ImVec2 min, ImVec2 max);
  void draw_versions_plot(const Snapshot& s, ImVec2 min, ImVec2 max);
  void draw_controls(const Snapshot& s);
  void draw_training_tab(const Snapshot& s);
  void draw_placement_tab(const Snapshot& s);
  void draw_replay_tab(const Snapshot& s);
  void draw_observe_tab(const Snapshot& s);
  // The curves plot's tooltip of each curve's value under the mouse.
  void curve_hover(const std::vector<Series>& series);
  // Appends presets to the presets file (a name left empty: "start N"); a
  // file that does not load is refused, not replaced.
  void append_presets(std::vector<Preset> added);
  void draw_seen(ImDrawList* dl, const Snapshot& s) const;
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
  // The robots' discs of what the scene shows (the placement, the replayed
  // step or the live episode's last frame), if it shows an assembly.
  std::optional<WorldBox> shown_box(const Snapshot& s) const;
  // A record by id among the recent, the failures and the pinned.
  std::shared_ptr<const EpisodeRecord> find_record(const Snapshot& s, uint64_t id) const;
  // A branch's original, kept by the app (the last kBranchOriginals), so that
  // the branch is drawn beside it after the session has let it go.
  void keep_original(const std::shared_ptr<const EpisodeRecord>& r);
  static constexpr size_t kBranchOriginals = 16;
  std::vector<std::shared_ptr<const EpisodeRecord>> branched_from_;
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
  std::string message_;         // the UI's own last message (screenshots, presets, runs)
  std::string caption_;         // the scene's caption, last frame
  double last_input_ = -1e9;    // steady-clock seconds of the last mouse, key or wheel input
  double map_asked_at_ = -1e9;  // steady-clock seconds of the last value map asked for
  bool message_error_ = false;
  std::string message_over_;  // the session's status (snap_'s) when message_ was said
  std::optional<MessageContext> message_context_;  // what message_ is about (none: not yet taken)
  MessageContext context() const;
  int ui_scale_ = 0;
  bool quit_ = false;
  // Each panel's own state (the structs above).
  PlacementState placement_;
  PushState push_;
  SceneViewState view_;
  ReplayState replay_;
  PlotsState plots_;
  ControlsState controls_;
  WheelState wheel_;
  CaptureState capture_;
};

// The speeds the app offers: × real time (¼ and ½: slow motion), 0 = as
// fast as possible; and how the speed menu names one.
const std::vector<double>& app_speeds();
std::string speed_label(double speed);

}  // namespace rodcarry::ui
