#include "core/sim/env.h"

#include <algorithm>
#include <cmath>

#include "core/sim/error.h"
#include "core/sim/starts.h"

namespace rodcarry {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::Running:
      return "running";
    case Outcome::Success:
      return "success";
    case Outcome::Wall:
      return "wall";
    case Outcome::Timeout:
      return "timeout";
  }
  return "?";
}

namespace {
void put(Obs& o, int at, const BodyState& b) {
  o[at + 0] = float(b.pose.x);
  o[at + 1] = float(b.pose.y);
  o[at + 2] = float(wrap_angle(b.pose.theta));
  o[at + 3] = float(b.vx);
  o[at + 4] = float(b.vy);
  o[at + 5] = float(b.omega);
}
}  // namespace

Obs observation(const WorldState& s, int self) {
  Obs o;
  put(o, 0, s.robots[self]);
  put(o, 6, s.rod);
  put(o, 12, s.robots[1 - self]);
  return o;
}

Env::Env(const TaskConfig& task, bool record_trajectory) : task_(task), record_(record_trajectory) {
  Rng rng(0);
  begin(draw_start(task_, StartDistribution::Paper, rng));
}

Env::~Env() = default;
Env::Env(Env&&) noexcept = default;
Env& Env::operator=(Env&&) noexcept = default;

std::array<Obs, 2> Env::reset(uint64_t seed) {
  Rng rng(seed, 0x5eed);
  begin(draw_start(task_, StartDistribution::Paper, rng));
  return observe();
}

std::array<Obs, 2> Env::reset(const InitialCondition& start) {
  if (auto problem = check_start(task_, start))
    throw InputError("invalid start: " + problem->message);
  begin(start);
  return observe();
}

void Env::begin(const InitialCondition& start) {
  // A fresh Box2D world per episode: no warm-starting cache survives from the
  // previous episode, so an episode depends on its start alone.
  world_ = std::make_unique<World>(task_, start);
  start_ = start;
  t_ = 0;
  done_ = false;
  distance_ = {0, 0};
  trajectory_.clear();
  tape_.start = start;
  tape_.actions.clear();
  tape_.pushes.clear();
  push_.reset();
  record();
}

void Env::restore(const EnvTape& tape) {
  if (auto problem = check_start(task_, tape.start))
    throw InputError("invalid start: " + problem->message);
  for (const auto& a : tape.actions)
    if (a[0] < 0 || a[0] >= kActions || a[1] < 0 || a[1] >= kActions)
      throw InputError("a tape action is not in [0, 3]");
  if (int(tape.actions.size()) > task_.horizon)
    throw InputError("a tape is longer than the horizon");
  Env replay(task_, record_);
  replay.begin(tape.start);
  size_t next_push = 0;
  for (size_t k = 0; k < tape.actions.size(); ++k) {
    if (next_push < tape.pushes.size() && tape.pushes[next_push].first == int(k))
      replay.set_push(tape.pushes[next_push++].second);
    else
      replay.set_push(std::nullopt);
    replay.step(tape.actions[k]);
    if (replay.done() && k + 1 != tape.actions.size())
      throw InputError("a tape goes on past the end of its episode");
  }
  replay.set_push(std::nullopt);  // the next step is the caller's: no hand unless set again
  *this = std::move(replay);
}

Frame frame_of(const WorldState& s) { return {{s.robots[0].pose, s.robots[1].pose}, s.rod.pose}; }

void Env::record() {
  if (record_) trajectory_.push_back(frame_of(world_->state()));
}

std::array<Obs, 2> Env::observe() const {
  const WorldState s = world_->state();
  return {observation(s, 0), observation(s, 1)};
}

float Env::reward_for(const TaskConfig& task, Outcome outcome) {
  const bool sparse = task.reward == RewardForm::Sparse;
  switch (outcome) {
    case Outcome::Success:
      return sparse ? 1.0f : float(task.reward_success);
    case Outcome::Wall:
      return sparse ? 0.0f : float(task.reward_wall);
    default:
      return sparse ? 0.0f : float(task.reward_step);
  }
}

bool Env::is_out(const TaskConfig& task, const WorldState& s) {
  const double face = -(task.room_half_size + task.wall_thickness) - task.robot_radius;
  return s.robots[0].pose.y < face && s.robots[1].pose.y < face;
}

StepResult Env::step_joint(int joint_action) {
  if (joint_action < 0 || joint_action >= kJointActions)
    throw InputError("joint action " + std::to_string(joint_action) + " is not in [0, 15]");
  return step({joint_action / kActions, joint_action % kActions});
}

StepResult Env::step(const std::array<int, 2>& actions) {
  for (int a : actions)
    if (a < 0 || a >= kActions)
      throw InputError("action " + std::to_string(a) + " is not in [0, 3]");
  const std::array<DriveCommand, 2> cmd = {action_command(task_, actions[0]),
                                           action_command(task_, actions[1])};
  tape_.actions.push_back(actions);
  if (push_) tape_.pushes.push_back({t_, *push_});
  world_->set_push(push_ ? &*push_ : nullptr);
  const WorldState before = world_->state();
  world_->clear_contacts();
  for (int k = 0; k < task_.substeps; ++k) {
    world_->substep(cmd);
    const Contacts& c = world_->contacts();
    if (c.robot_wall[0] || c.robot_wall[1]) break;  // the episode ends at the first touch
  }
  ++t_;

  const WorldState s = world_->state();
  for (int i = 0; i < 2; ++i)
    distance_[i] += std::hypot(s.robots[i].pose.x - before.robots[i].pose.x,
                               s.robots[i].pose.y - before.robots[i].pose.y);
  record();

  StepResult r;
  r.obs = {observation(s, 0), observation(s, 1)};
  const Contacts& c = world_->contacts();
  r.info.rod_contact = c.rod_wall;
  if (c.robot_wall[0] || c.robot_wall[1]) {
    r.info.outcome = Outcome::Wall;  // a touch outranks getting out in the same step
    r.info.wall_robot = c.robot_wall[0] ? 0 : 1;
    r.info.wall = c.wall[r.info.wall_robot];
    r.terminated = true;
  } else if (is_out(task_, s)) {
    r.info.outcome = Outcome::Success;
    r.terminated = true;
  } else if (t_ >= task_.horizon) {
    r.info.outcome = Outcome::Timeout;
    r.truncated = true;
  }
  const float rew = reward_for(task_, r.info.outcome);
  r.rewards = {rew, rew};
  done_ = r.terminated || r.truncated;
  return r;
}

}  // namespace rodcarry
