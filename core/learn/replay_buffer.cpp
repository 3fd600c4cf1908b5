#include "core/learn/replay_buffer.h"

#include <algorithm>

namespace rodcarry {

ReplayBuffer::ReplayBuffer(int64_t capacity, int obs_size)
    : capacity_(capacity),
      obs_size_(obs_size),
      obs_(size_t(capacity) * obs_size),
      next_obs_(size_t(capacity) * obs_size),
      reward_(size_t(capacity)),
      discount_(size_t(capacity)),
      action_(size_t(capacity)) {}

void ReplayBuffer::push(const float* obs, int action, float reward, const float* next_obs,
                        float discount) {
  const size_t at = size_t(next_);
  std::copy(obs, obs + obs_size_, obs_.begin() + at * obs_size_);
  std::copy(next_obs, next_obs + obs_size_, next_obs_.begin() + at * obs_size_);
  action_[at] = action;
  reward_[at] = reward;
  discount_[at] = discount;
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++pushed_;
}

void ReplayBuffer::sample(int batch, Rng& rng, TransitionBatch& out) const {
  out.size = batch;
  out.obs.resize(size_t(batch) * obs_size_);
  out.next_obs.resize(size_t(batch) * obs_size_);
  out.reward.resize(batch);
  out.discount.resize(batch);
  out.action.resize(batch);
  for (int b = 0; b < batch; ++b) {
    const size_t i = size_t(rng.next() % uint64_t(size_));
    std::copy_n(obs_.begin() + i * obs_size_, obs_size_, out.obs.begin() + size_t(b) * obs_size_);
    std::copy_n(next_obs_.begin() + i * obs_size_, obs_size_, out.next_obs.begin() + size_t(b) * obs_size_);
    out.reward[b] = reward_[i];
    out.discount[b] = discount_[i];
    out.action[b] = action_[i];
  }
}

}  // namespace rodcarry
