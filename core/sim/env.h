#pragma once
// The rod-carrying task as a two-agent environment, in the style of a
// PettingZoo parallel env: reset returns both robots' observations, step takes
// both actions (or one joint action) and returns observations, rewards,
// terminated / truncated and the outcome. The reward function is
// `Env::reward_for` (docs/design.md §2).
#include <array>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/geometry.h"
#include "core/sim/rng.h"
#include "core/sim/world.h"

namespace rodcarry {

using Obs = std::array<float, kObsSize>;

enum class Outcome { Running, Success, Wall, Timeout };
const char* outcome_name(Outcome o);

struct StepInfo {
  Outcome outcome = Outcome::Running;
  int wall_robot = -1;       // 0 or 1 when outcome is Wall
  Wall wall = Wall::East;    // the wall it touched
  bool rod_contact = false;  // the rod touched a wall during this step (not terminal)
};

struct StepResult {
  std::array<Obs, 2> obs;          // robot 1, robot 2; obs[0] is also the centralized view
  std::array<float, 2> rewards{};  // the same for both robots (a team reward)
  bool terminated = false;         // success or wall contact
  bool truncated = false;          // the horizon was reached
  StepInfo info;
};

// One frame of a recorded trajectory.
struct Frame {
  std::array<Pose2, 2> robots;
  Pose2 rod;
};
Frame frame_of(const WorldState& s);

// Everything an episode's state is made of: its start and the actions
// taken since. The physics is deterministic, so replaying a tape from a fresh
// world gives the exact state (poses, velocities, contacts, solver caches).
struct EnvTape {
  InitialCondition start;
  std::vector<std::array<int, 2>> actions;  // per step, both robots'
  std::vector<std::pair<int, Push>>
      pushes;  // (step, push) for the steps a hand acted, in step order
};

class Env {
 public:
  explicit Env(const TaskConfig& task, bool record_trajectory = true);
  ~Env();
  Env(Env&&) noexcept;
  Env& operator=(Env&&) noexcept;

  // A random start of the paper distribution (core/starts.h) drawn from `seed`.
  std::array<Obs, 2> reset(uint64_t seed);
  // A given start; throws InputError (and leaves the env as it was) if invalid.
  std::array<Obs, 2> reset(const InitialCondition& start);

  StepResult step(const std::array<int, 2>& actions);
  // Centralized view: index = 4 · a1 + a2.
  StepResult step_joint(int joint_action);

  // The episode so far, and its exact state back from a tape (InputError for
  // an invalid start or action; the env is then left as it was).
  const EnvTape& tape() const { return tape_; }
  // Moves the tape out (the env is about to start a new episode).
  EnvTape take_tape() { return std::move(tape_); }
  void restore(const EnvTape& tape);
  // A hand pulling a body from the next step on (nullopt: let go). The
  // policy keeps acting; the tape records it.
  void set_push(const std::optional<Push>& push) { push_ = push; }
  const std::optional<Push>& push() const { return push_; }

  // The observations of the current state.
  std::array<Obs, 2> observe() const;
  WorldState state() const { return world_->state(); }
  const InitialCondition& start() const { return start_; }
  int steps() const { return t_; }
  bool done() const { return done_; }
  // Path length of each robot so far in this episode.
  const std::array<double, 2>& distance() const { return distance_; }
  double total_distance() const { return distance_[0] + distance_[1]; }
  const std::vector<Frame>& trajectory() const { return trajectory_; }
  const TaskConfig& task() const { return task_; }
  const World& world() const { return *world_; }

  // Dense +400 / -100 / -0.1, or sparse 1 / 0 (docs/design.md §2).
  static float reward_for(const TaskConfig& task, Outcome outcome);
  // Both robot discs wholly south of the doorway's outer face.
  static bool is_out(const TaskConfig& task, const WorldState& s);

 private:
  void begin(const InitialCondition& start);
  void record();

  TaskConfig task_;
  bool record_;
  std::unique_ptr<World> world_;
  InitialCondition start_;
  int t_ = 0;
  bool done_ = false;
  std::array<double, 2> distance_{};
  std::vector<Frame> trajectory_;
  EnvTape tape_;
  std::optional<Push> push_;
};

// Builds an observation of robot `self`: self, rod, teammate (docs/design.md §2).
Obs observation(const WorldState& s, int self);

}  // namespace rodcarry
