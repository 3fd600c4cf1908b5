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
  // Prioritized batches only: each transition's slot and its importance-
  // sampling weight (the largest of the batch is 1). Empty for uniform batches.
  std::vector<int64_t> slot;
  std::vector<float> weight;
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

  // Prioritized replay (train.priority = α > 0): from now on transition i is
  // drawn with probability P(i) = pᵢ^α / Σ p^α, where pᵢ is its last |TD
  // error| + 0.001 and a new transition gets the largest p so far (1 at
  // first). sample_prioritized() draws one transition from each of `batch`
  // equal slices of Σ p^α and gives each the weight (N·P(i))^-β divided by
  // the batch's largest; set_priorities() stores the batch's new |TD errors|.
  void enable_priorities(double alpha);
  bool prioritized() const { return alpha_ > 0; }
  void sample_prioritized(int batch, double beta, Rng& rng, TransitionBatch& out);
  void set_priorities(const std::vector<int64_t>& slots, const std::vector<float>& td_errors);

  // The whole memory as bytes (its filled part, with the priorities when
  // prioritized), and back. load() throws InputError for bytes of another
  // capacity or observation size, or damaged; a prioritized memory loaded
  // from bytes without priorities starts every transition at p = 1.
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
  double alpha_ = 0, max_priority_ = 1;
  size_t leaves_ = 0;
  std::vector<double> tree_;  // sum tree of p^α: node k holds the sum of its children 2k and 2k+1
  void set_leaf(size_t slot, double value);
  void rebuild_sums();
  void resize(int batch, TransitionBatch& out) const;
  void copy_out(size_t i, int b, TransitionBatch& out) const;
  void drop_overwritten();
  bool stored(int64_t seq) const { return seq < pushed_ && seq >= pushed_ - size_; }
};

}  // namespace rodcarry
