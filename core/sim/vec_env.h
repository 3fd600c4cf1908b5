#pragma once
// N environments stepped with one call, auto-resetting, with their
// observations in one contiguous buffer (N × 2 × 18 floats) so that a learner
// evaluates its network once for all of them and both robots.
#include <functional>
#include <vector>

#include "core/sim/env.h"

namespace rodcarry {

class VecEnv {
 public:
  // Draws each new start with `sampler` when given, else from the paper distribution.
  using StartSampler = std::function<InitialCondition(Rng&, int env)>;

  VecEnv(const TaskConfig& task, int n, uint64_t seed, StartSampler sampler = nullptr);

  int size() const { return int(envs_.size()); }
  // Observations of all envs: obs()[(e * 2 + robot) * 18 + k].
  const std::vector<float>& obs() const { return obs_; }

  // Steps every env with actions[e * 2 + robot]. Envs whose episode ended are
  // reset at once; their last observation is kept in final_obs().
  void step(const std::vector<int>& actions);

  // Results of the last step, per env.
  const std::vector<float>& rewards() const { return rewards_; }
  const std::vector<uint8_t>& terminated() const { return terminated_; }
  const std::vector<uint8_t>& truncated() const { return truncated_; }
  const std::vector<StepInfo>& infos() const { return infos_; }
  // Observation that the last step produced, before any reset (what a learner
  // bootstraps from on truncation).
  const std::vector<float>& final_obs() const { return final_obs_; }
  // Steps of the episode that just ended in env e (valid where it ended).
  int episode_steps(int e) const { return ended_steps_[e]; }
  // The last frame of the episode that just ended in env e (before its reset).
  const Frame& ended_frame(int e) const { return ended_frames_[size_t(e)]; }
  // The tape of the episode that just ended in env e (before its reset).
  const EnvTape& ended_tape(int e) const { return ended_tapes_[size_t(e)]; }

  Env& env(int e) { return *envs_[e]; }

  // The exact state of every env (its episode's tape and its start stream),
  // for a checkpoint that resumes as if never interrupted.
  struct State {
    std::vector<EnvTape> tapes;
    std::vector<std::array<uint64_t, 4>> rngs;
  };
  State state() const;
  // Throws InputError when the state does not fit (env count, tapes).
  void restore(const State& s);

 private:
  void reset_env(int e);
  void write_obs(std::vector<float>& dst, int e, const std::array<Obs, 2>& o);

  TaskConfig task_;
  StartSampler sampler_;
  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<Rng> rngs_;
  std::vector<float> obs_, final_obs_, rewards_;
  std::vector<uint8_t> terminated_, truncated_;
  std::vector<StepInfo> infos_;
  std::vector<int> ended_steps_;
  std::vector<Frame> ended_frames_;
  std::vector<EnvTape> ended_tapes_;
};

}  // namespace rodcarry
