#pragma once
// What the app's worker thread publishes for the UI and what the UI sends
// back (docs/app.md, "Threads"). Plain data: no LibTorch header is included
// here or in session.h, so the UI compiles without Torch (the build checks
// it: Torch's include directories do not reach ui/).
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/env.h"
#include "core/sim/run_dir.h"
#include "core/sim/wheel.h"

namespace rodcarry {

// One finished (or running) episode as the scene and the plots show it.
struct EpisodeRecord {
  std::vector<Frame> frames;                // frames[0] is the start
  std::vector<std::array<float, 2>> max_q;  // per step, robots 1 and 2 (paper scale)
  std::vector<float> action_q;              // per step: controllers × actions
  int controllers = 2, actions = 4;
  Outcome outcome = Outcome::Running;
  int steps = 0;
  double distance = 0, delta_q = 0;
  bool has_q = false;
  std::string source;  // "greedy homogeneous", "training episode 123, ε = 0.05", ...
  // Where a watched episode began, for the replay list: "case 3", "the placed
  // start", "branch of #8 at step 40" (empty: a random start, or training).
  std::string start;
  int64_t training_episode =
      0;  // its number among the run's (member 1's) learner episodes (0: not a training episode)
  uint64_t id = 0;  // unique within a session: a replay slot shows the same record while it lives
  std::vector<float> observations;  // per step: both robots' 2 × 18 floats (what the policy saw)
  std::vector<uint8_t> perturbed;   // per step: 1 where a hand pulled a body
  // Per step: 1 or 2 where a person drove that robot (the wheel), 0 where the policy drove both.
  std::vector<uint8_t> driven;
  // Watched episodes: where a body touched a wall after each step (`step`:
  // the frame it shows in), and how hard; in step order.
  struct Touch {
    int step = 0;
    ContactPoint contact;
  };
  std::vector<Touch> contacts;
  EnvTape tape;  // start, actions and pushes: branching restores any step exactly
  // A branch (set from its first step, so the running branch is drawn beside
  // its original too): the record it was branched from, and at which step.
  uint64_t branch_of = 0;
  int branch_step = 0;
  // It began at rest from a placement edited at that step, so its frame 0 is
  // the original's step branch_step; a plain branch carries the original's
  // first branch_step steps and lines up by itself.
  bool branch_edited = false;
};

// The Q-values at a start placed by hand, for the placement's Q panel.
struct Probe {
  InitialCondition start;
  std::vector<float> action_q;  // controllers × actions, paper scale
  int controllers = 2, actions = 4;
};

// A value map over the room (docs/app.md): one cell per rod-centre position
// of an n × n grid, for the rod angle and headings it was asked for.
// Action: robot 1's greedy action; Action2: robot 2's.
enum class MapKind { None, Robot1, Robot2, DeltaQ, Action, Action2 };
const char* map_kind_name(MapKind k);
struct ValueMapRequest {
  MapKind kind = MapKind::None;
  double phi = 0, theta1 = 0, theta2 = 0;  // rod angle and the robots' headings
  int n = 64;
  bool operator==(const ValueMapRequest& o) const {
    return kind == o.kind && phi == o.phi && theta1 == o.theta1 && theta2 == o.theta2 && n == o.n;
  }
};
struct ValueMap {
  ValueMapRequest request;
  double x0 = 0, y0 = 0, cell = 0;  // centre of cell (0, 0) and the spacing (m)
  std::vector<float>
      value;  // n × n, row-major from the south-west; NaN where the start is not valid
  std::vector<uint8_t> action;  // the greedy action per cell (Action: robot 1 × 4 + robot 2)
  float vmin = 0, vmax = 0;
  double seconds = 0;  // what computing it took
  uint64_t model = 0;  // the model it was computed with (Snapshot::model_version)
};

// Checkpoints of a run, to value one episode by each (the paper's case study).
struct ModelVersion {
  std::string name, path;  // "step_1000000", "final", "best"
  int64_t interactions = 0;
};
struct VersionCurves {
  uint64_t record = 0;                                   // the episode they value
  std::vector<int> versions;                             // indices into Snapshot::versions
  std::vector<std::vector<std::array<float, 2>>> max_q;  // per version, per step
  std::vector<double> delta_q;                           // per version
};

// One point per training episode of the curves the app plots.
struct HistoryPoint {
  int64_t step = 0;  // interactions at the episode's end
  float avg_return = 0, success100 = 0, loss = 0, epsilon = 0, delta_q = 0;
  float seconds = 0;  // of training at the episode's end (progress.csv's wall_time)
};
enum class HistoryField { AvgReturn, Success100, Loss, Epsilon, DeltaQ };
float history_value(const HistoryPoint& p, HistoryField f);

// An append-only log of HistoryPoints whose copy costs the same at episode
// 10 and at episode 500,000: full chunks are immutable and shared between
// copies; only the last, partly filled chunk is copied.
class History {
 public:
  static constexpr size_t kChunk = 256;
  void push(const HistoryPoint& p);
  void clear();
  size_t size() const { return sealed_count_ * kChunk + tail_.size(); }
  bool empty() const { return size() == 0; }
  const HistoryPoint& operator[](size_t i) const;
  const HistoryPoint& back() const { return (*this)[size() - 1]; }

  // min, max and sum of a field over points [i0, i1), in O(chunks + kChunk)
  // through per-chunk summaries: what a plot needs per pixel column.
  struct Range {
    float min = 0, max = 0;
    double sum = 0;
    size_t count = 0;
  };
  Range range(HistoryField f, size_t i0, size_t i1) const;

 private:
  struct Chunk {
    std::array<HistoryPoint, kChunk> points;
    std::array<Range, 5> summary;  // per HistoryField
  };
  using Chunks = std::vector<std::shared_ptr<const Chunk>>;
  std::shared_ptr<const Chunks> sealed_ = std::make_shared<const Chunks>();
  size_t sealed_count_ = 0;
  std::vector<HistoryPoint> tail_;
};

enum class Activity { Idle, Watching, Training, Paused };
const char* activity_name(Activity a);

// An error from the worker: what kind, and the one-line message.
struct SessionError {
  enum class Kind { None, Input, Training, Io };
  Kind kind = Kind::None;
  std::string message;
  explicit operator bool() const { return kind != Kind::None; }
};

struct Snapshot {
  uint64_t version = 0;
  Activity activity = Activity::Idle;
  bool has_trainer = false;  // a training run exists (running or paused)
  bool stopping =
      false;  // the run is writing its checkpoint and final/ (it ends when that is done)
  bool has_policy = false;    // a model is loaded for greedy runs
  std::optional<Algo> algo;   // of the trainer, else of the loaded model
  std::string model_source;   // where the loaded model came from
  bool model_is_run = false;  // the policy is the model of the training run just stopped
  std::string run_dir;        // the training run's directory
  std::string status;         // the last message (a command's result)
  SessionError error;         // the last command's error, if it failed
  double speed = 2;           // × real time; 0 = as fast as possible
  // Steps of watching taken in this session (a count that only grows), and
  // the gate a recording sets: watching takes no step past it (0: no gate).
  uint64_t watch_steps = 0;
  uint64_t watch_gate = 0;
  // Training counters; epsilon, loss and steps_per_s describe a running
  // learner and are empty otherwise. With several members (train.members),
  // interactions and steps_per_s are each member's (the scene shows member
  // 1), episodes all of theirs.
  int64_t interactions = 0, episodes = 0;
  int members = 1;
  std::optional<double> epsilon, loss, steps_per_s;
  // Validation of the run (train.select_every; 0: off): the last verdict
  // (-1 before the first) at `validated_at` interactions of each member, and
  // the time to policy so far (run.json's).
  int64_t select_every = 0, validated_at = -1;
  double validation = -1;
  std::vector<PolicyTime> time_to_policy;
  // The episode on screen, in progress.
  EpisodeRecord live;
  std::array<int, 2> last_actions{};  // per robot
  // The wheel: the robot a person drives (0 or 1; -1 none), what they hold,
  // and what the robot does with nothing held: the last action driven (hold)
  // or the policy's (hand back).
  int wheel = -1;
  bool wheel_hold = false;
  WheelInput wheel_input;
  double running_dq = 0;
  // One point per training episode of the run.
  History history;
  // The last finished episodes on screen, oldest first.
  std::deque<std::shared_ptr<const EpisodeRecord>> recorded;
  // Every watched episode that failed (a wall or the time limit), oldest
  // first, the last SessionOptions::keep_failures of them.
  std::deque<std::shared_ptr<const EpisodeRecord>> failures;
  uint64_t model_version = 0;  // changes whenever the policy the maps and probes use changes
  std::shared_ptr<const Probe> probe;
  std::shared_ptr<const ValueMap> value_map;
  std::string versions_run;  // the run whose checkpoints are listed
  std::vector<ModelVersion> versions;
  std::shared_ptr<const VersionCurves> version_curves;
};

struct BranchRequest {
  uint64_t record = 0;  // which recorded episode
  int step = 0;         // from which of its steps
  std::optional<InitialCondition>
      edited;  // a placement edited there: a new start at rest instead of the exact state
  // The record itself, where the app holds it (one it keeps pinned may have
  // left the session's lists); else the session looks `record` up.
  std::shared_ptr<const EpisodeRecord> source;
};
struct VersionRequest {
  uint64_t record = 0;
  std::vector<int> versions;
};

struct PendingCommands {
  std::optional<Algo> start_training;  // algorithm of a new run
  bool pause = false, resume = false, stop = false, single_step = false, reset = false,
       new_episode = false;
  std::optional<double> speed;
  // While recording what is watched: the step count the worker may reach
  // (one past the step just recorded), so that under load every step is in
  // the video and the episode slows to the frames; 0 lifts the gate.
  std::optional<uint64_t> watch_gate;
  std::optional<std::string> load_model, save_model;
  std::optional<InitialCondition> run_from;
  std::string run_from_name;  // what that start is ("case 3"); empty: "the placed start"
  std::optional<InitialCondition> probe;  // Q-values of a placed start
  std::optional<Push> push;  // a hand on the running episode (its target moves with the mouse)
  bool release = false;      // the hand lets go
  std::optional<ValueMapRequest> value_map;  // (re)compute the value map
  std::optional<BranchRequest> branch;
  std::optional<std::string> open_versions;  // list a run's checkpoints
  std::optional<VersionRequest> version_curves;
  std::optional<int> wheel;               // take the wheel of robot 0 or 1; -1: give it back
  std::optional<WheelInput> wheel_input;  // the directions held now
  std::optional<WheelInput> wheel_step;   // a Step driven by these directions (paused)
  std::optional<bool> wheel_hold;         // nothing held: hold the last action, or the policy's
  bool any() const {
    return start_training || pause || resume || stop || single_step || reset || new_episode ||
           speed || watch_gate || load_model || save_model || run_from || probe || push ||
           release || value_map || branch || open_versions || version_curves || wheel ||
           wheel_input || wheel_step || wheel_hold;
  }
};

}  // namespace rodcarry
