#pragma once
// A preallocated ring of transitions (s, a, G, s', discount). G is the
// (possibly n-step) return and discount = γⁿ · (1 − terminal), so the learner
// needs no episode bookkeeping: target = G + discount · Q_target(s', a*).
// Transitions may be marked (train.stall_replay: the last steps of episodes
// that timed out); a share of each batch can then be drawn from the marked ones.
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

  // Returns the transition's sequence number (pushed() before the push).
  int64_t push(const float* obs, int action, float reward, const float* next_obs, float discount);
  // Marks the transition of sequence number `seq`; one already overwritten
  // (or never pushed) is ignored, and so is a second mark of the same one.
  void mark(int64_t seq);
  // Uniform sample with replacement; with `marked` > 0 the last `marked` of
  // the batch are drawn uniformly from the marked transitions still stored
  // (uniformly from all when there are none).
  void sample(int batch, Rng& rng, TransitionBatch& out, int marked = 0);
  // Marked transitions still stored.
  int64_t marked();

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
  std::vector<int64_t> marks_;      // sequence numbers; overwritten ones are dropped lazily
  std::vector<uint8_t> is_marked_;  // per slot, so that a transition is marked once
  size_t compact_at_ = 1024;
  void drop_overwritten();
  bool stored(int64_t seq) const { return seq < pushed_ && seq >= pushed_ - size_; }
};

}  // namespace rodcarry
