#pragma once
// A preallocated ring of transitions (s, a, G, s', discount). G is the
// (possibly n-step) return and discount = γⁿ · (1 − terminal), so the learner
// needs no episode bookkeeping: target = G + discount · Q_target(s', a*).
#include <cstdint>
#include <string>
#include <vector>

#include "core/sim/rng.h"

namespace rodcarry {

struct TransitionBatch {
  std::vector<float> obs, next_obs, reward, discount;
  std::vector<int64_t> action;
  int size = 0;
};

class ReplayBuffer {
 public:
  ReplayBuffer(int64_t capacity, int obs_size);

  void push(const float* obs, int action, float reward, const float* next_obs, float discount);
  // Uniform sample with replacement.
  void sample(int batch, Rng& rng, TransitionBatch& out) const;

  // The whole memory as bytes (its filled part), and back. load() throws
  // InputError for bytes of another capacity or observation size, or damaged.
  std::string save() const;
  void load(const std::string& bytes);

  int64_t size() const { return size_; }
  int64_t capacity() const { return capacity_; }
  int64_t pushed() const { return pushed_; }
  int obs_size() const { return obs_size_; }

 private:
  int64_t capacity_;
  int obs_size_;
  int64_t next_ = 0, size_ = 0, pushed_ = 0;
  std::vector<float> obs_, next_obs_, reward_, discount_;
  std::vector<int64_t> action_;
};

}  // namespace rodcarry
