#include "core/sim/vec_env.h"

#include <algorithm>

#include "core/sim/error.h"
#include "core/sim/starts.h"

namespace rodcarry {

VecEnv::VecEnv(const TaskConfig& task, int n, uint64_t seed, StartSampler sampler)
    : task_(task), sampler_(std::move(sampler)) {
  for (int e = 0; e < n; ++e) {
    envs_.push_back(std::make_unique<Env>(task_, /*record_trajectory=*/false));
    rngs_.emplace_back(seed, 1000 + uint64_t(e));
  }
  obs_.assign(size_t(n) * 2 * kObsSize, 0.f);
  final_obs_ = obs_;
  rewards_.assign(n, 0.f);
  terminated_.assign(n, 0);
  truncated_.assign(n, 0);
  infos_.assign(n, StepInfo{});
  ended_steps_.assign(n, 0);
  ended_frames_.assign(size_t(n), Frame{});
  ended_tapes_.assign(size_t(n), EnvTape{});
  for (int e = 0; e < n; ++e) reset_env(e);
}

void VecEnv::write_obs(std::vector<float>& dst, int e, const std::array<Obs, 2>& o) {
  float* p = dst.data() + size_t(e) * 2 * kObsSize;
  std::copy(o[0].begin(), o[0].end(), p);
  std::copy(o[1].begin(), o[1].end(), p + kObsSize);
}

void VecEnv::reset_env(int e) {
  const InitialCondition ic =
      sampler_ ? sampler_(rngs_[e], e) : draw_start(task_, StartDistribution::Paper, rngs_[e]);
  write_obs(obs_, e, envs_[e]->reset(ic));
}

VecEnv::State VecEnv::state() const {
  State s;
  for (size_t e = 0; e < envs_.size(); ++e) {
    s.tapes.push_back(envs_[e]->tape());
    s.rngs.push_back(rngs_[e].state());
  }
  return s;
}

void VecEnv::restore(const State& s) {
  if (s.tapes.size() != envs_.size() || s.rngs.size() != envs_.size())
    throw InputError("the saved state has " + std::to_string(s.tapes.size()) + " envs, not " +
                     std::to_string(envs_.size()));
  for (size_t e = 0; e < envs_.size(); ++e) {
    envs_[e]->restore(s.tapes[e]);
    if (envs_[e]->done()) throw InputError("a saved env episode has ended");
    rngs_[e].set_state(s.rngs[e]);
    write_obs(obs_, int(e), envs_[e]->observe());
  }
}

void VecEnv::step(const std::vector<int>& actions) {
  for (int e = 0; e < size(); ++e) {
    Env& env = *envs_[e];
    StepResult r = env.step({actions[size_t(e) * 2], actions[size_t(e) * 2 + 1]});
    rewards_[e] = r.rewards[0];
    terminated_[e] = r.terminated;
    truncated_[e] = r.truncated;
    infos_[e] = r.info;
    write_obs(final_obs_, e, r.obs);
    if (r.terminated || r.truncated) {
      ended_steps_[e] = env.steps();
      ended_frames_[size_t(e)] = frame_of(env.state());
      ended_tapes_[size_t(e)] = env.take_tape();
      reset_env(e);
    } else {
      write_obs(obs_, e, r.obs);
    }
  }
}

}  // namespace rodcarry
