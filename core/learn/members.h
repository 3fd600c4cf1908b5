#pragma once
// The members of a run (train.members > 1, core/learn/run.h) stepping side by
// side: member 0 on the caller's thread, each other member in chunks on a
// thread of its own, at most a few vector steps ahead of member 0 (so that a
// pause, the app's, holds them too) and never past the next meeting point
// (a checkpoint, a validation, the end), where all of them meet at the same
// count. The episodes they finish come out in the order lockstep would give:
// by step, then member. One member is stepped on the caller's thread alone.
#include <atomic>
#include <exception>
#include <memory>
#include <vector>

#include "core/learn/trainer.h"
#include "core/learn/worker.h"
#include "core/sim/progress.h"

namespace rodcarry {

class Members {
 public:
  Members() = default;
  Members(std::vector<std::unique_ptr<Trainer>> trainers, int torch_threads);
  ~Members();  // a chunk still running finishes first; what it threw is dropped
  Members(Members&&);
  Members& operator=(Members&&);

  size_t size() const { return trainers_.size(); }
  Trainer& operator[](size_t k) { return *trainers_[k]; }
  const Trainer& operator[](size_t k) const { return *trainers_[k]; }
  std::vector<std::unique_ptr<Trainer>>& trainers() { return trainers_; }
  bool done() const;
  int64_t total_interactions() const;
  int64_t total_episodes_trained() const;  // every member's trainer count
  int64_t most_episodes() const;           // the most one member has

  // One step of member 0, the others running on towards min(meet, member
  // 0's count + lead) meanwhile; at `meet` (or the end) every member is
  // brought to member 0's count. Rethrows what a member's chunk threw.
  void step(int64_t meet, int64_t lead);
  // Every member at the count of the one furthest on (a no-op before the first step).
  void sync();
  // Waits for every running chunk (their errors wait for the next step()).
  void quiesce();
  // Ends every running chunk at its member's next vector step and waits for
  // it: for a copy of the networks, which then waits for one vector step
  // instead of up to a whole lead. The members go on at the next step();
  // what they train is the same (a chunk's end is not in any member's data).
  void interrupt_chunks();
  // The rows of the vector steps every member has made, in lockstep order
  // (by step, then member), unnumbered; they are then no longer held.
  std::vector<EpisodeRow> take_rows();
  bool started() const { return busy_.size() == trainers_.size() && !trainers_.empty(); }

 private:
  void start();
  void start_chunk(size_t k, int64_t target);
  void collect(size_t k, bool block);
  void rethrow_chunk_error();
  void bring_to(int64_t n);

  std::vector<std::unique_ptr<Trainer>> trainers_;
  int torch_threads_ = 1;
  std::vector<std::unique_ptr<Worker>> workers_;  // members 1.. step on these
  // Set by interrupt_chunks(): every chunk ends at its next vector step
  // (shared with the running chunks; a move hands it on with them).
  std::shared_ptr<std::atomic<bool>> pausing_ = std::make_shared<std::atomic<bool>>(false);
  std::vector<char> busy_;                           // member k's chunk is running
  std::vector<int64_t> reached_;                     // member k's interactions when last seen
  std::vector<std::vector<EpisodeRow>> chunk_rows_;  // a running chunk's (its thread's)
  std::vector<std::vector<EpisodeRow>> queued_;      // rows not yet taken, per member
  std::exception_ptr chunk_error_;                   // what a chunk threw, for the next step()
};

}  // namespace rodcarry
