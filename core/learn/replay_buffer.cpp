#include "core/learn/replay_buffer.h"

#include <algorithm>
#include <cstring>

#include "core/sim/error.h"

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

namespace {
constexpr char kMagic[8] = {'R', 'C', 'R', 'B', 'U', 'F', '0', '1'};
template <class T>
void put(std::string& out, const T* p, size_t n) {
  out.append(reinterpret_cast<const char*>(p), sizeof(T) * n);
}
template <class T>
bool take(const std::string& in, size_t& at, T* p, size_t n) {
  if (in.size() - at < sizeof(T) * n) return false;
  std::memcpy(p, in.data() + at, sizeof(T) * n);
  at += sizeof(T) * n;
  return true;
}
}  // namespace

std::string ReplayBuffer::save() const {
  std::string out(kMagic, sizeof kMagic);
  const int64_t head[5] = {capacity_, obs_size_, next_, size_, pushed_};
  put(out, head, 5);
  const size_t n = size_t(size_);
  put(out, obs_.data(), n * obs_size_);
  put(out, next_obs_.data(), n * obs_size_);
  put(out, reward_.data(), n);
  put(out, discount_.data(), n);
  put(out, action_.data(), n);
  return out;
}

void ReplayBuffer::load(const std::string& in) {
  size_t at = sizeof kMagic;
  int64_t head[5];
  if (in.size() < sizeof kMagic || std::memcmp(in.data(), kMagic, sizeof kMagic) != 0 || !take(in, at, head, 5))
    throw InputError("the replay memory file is not one (damaged or of another version)");
  if (head[0] != capacity_ || head[1] != obs_size_ || head[3] < 0 || head[3] > capacity_ || head[2] < 0 ||
      head[2] >= capacity_ || head[4] < head[3])
    throw InputError("the replay memory file is of another capacity or observation size");
  const size_t n = size_t(head[3]);
  if (in.size() != at + n * (2 * size_t(obs_size_) * 4 + 4 + 4 + 8))
    throw InputError("the replay memory file is truncated");
  take(in, at, obs_.data(), n * obs_size_);
  take(in, at, next_obs_.data(), n * obs_size_);
  take(in, at, reward_.data(), n);
  take(in, at, discount_.data(), n);
  take(in, at, action_.data(), n);
  next_ = head[2];
  size_ = head[3];
  pushed_ = head[4];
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
