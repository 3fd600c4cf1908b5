#include "core/learn/members.h"

#include <algorithm>
#include <climits>

namespace rodcarry {

Members::Members(std::vector<std::unique_ptr<Trainer>> trainers, int torch_threads)
    : trainers_(std::move(trainers)), torch_threads_(torch_threads) {}

Members::~Members() {
  try {
    quiesce();
  } catch (...) {
  }
}

Members::Members(Members&& o)
    : trainers_(std::move(o.trainers_)),
      torch_threads_(o.torch_threads_),
      workers_(std::move(o.workers_)),
      pausing_(std::move(o.pausing_)),
      busy_(std::move(o.busy_)),
      reached_(std::move(o.reached_)),
      chunk_rows_(std::move(o.chunk_rows_)),
      queued_(std::move(o.queued_)),
      chunk_error_(o.chunk_error_) {
  o.pausing_ = std::make_shared<std::atomic<bool>>(false);
}

Members& Members::operator=(Members&& o) {
  if (this != &o) {
    try {
      quiesce();
    } catch (...) {
    }
    workers_.clear();  // (before the trainers they step)
    trainers_ = std::move(o.trainers_);
    torch_threads_ = o.torch_threads_;
    workers_ = std::move(o.workers_);
    pausing_ = std::move(o.pausing_);  // the running chunks' flag
    o.pausing_ = std::make_shared<std::atomic<bool>>(false);
    busy_ = std::move(o.busy_);
    reached_ = std::move(o.reached_);
    chunk_rows_ = std::move(o.chunk_rows_);
    queued_ = std::move(o.queued_);
    chunk_error_ = o.chunk_error_;
  }
  return *this;
}

bool Members::done() const {
  for (const auto& m : trainers_)
    if (!m->done()) return false;
  return true;
}

int64_t Members::total_interactions() const {
  int64_t n = 0;
  for (const auto& m : trainers_) n += m->interactions();
  return n;
}

int64_t Members::total_episodes_trained() const {
  int64_t n = 0;
  for (const auto& m : trainers_) n += m->episodes();
  return n;
}

int64_t Members::most_episodes() const {
  int64_t n = 0;
  for (const auto& m : trainers_) n = std::max(n, m->episodes());
  return n;
}

void Members::start() {
  const size_t members = trainers_.size();
  busy_.assign(members, 0);
  chunk_rows_.assign(members, {});
  queued_.assign(members, {});
  reached_.clear();
  for (const auto& m : trainers_) reached_.push_back(m->interactions());
}

void Members::start_chunk(size_t k, int64_t target) {
  Trainer& m = *trainers_[k];
  if (busy_[k] || m.done() || m.interactions() >= target) return;
  while (workers_.size() + 1 < trainers_.size())
    workers_.push_back(std::make_unique<Worker>(torch_threads_));
  busy_[k] = 1;
  std::vector<EpisodeRow>& out = chunk_rows_[k];
  workers_[k - 1]->run([&m, &out, target, pausing = pausing_] {
    while (!m.done() && m.interactions() < target && !pausing->load()) {
      m.step();
      out.insert(out.end(), m.recent().begin(), m.recent().end());
    }
  });
}

void Members::collect(size_t k, bool block) {
  if (!busy_[k] || (!block && !workers_[k - 1]->finished())) return;
  busy_[k] = 0;
  try {
    workers_[k - 1]->wait();
  } catch (...) {  // TrainingDiverged, IoError: thrown by the next step() or meeting
    if (!chunk_error_) chunk_error_ = std::current_exception();
  }
  reached_[k] = trainers_[k]->interactions();
  queued_[k].insert(queued_[k].end(), chunk_rows_[k].begin(), chunk_rows_[k].end());
  chunk_rows_[k].clear();
}

void Members::rethrow_chunk_error() {
  if (!chunk_error_) return;
  auto e = chunk_error_;
  chunk_error_ = nullptr;
  std::rethrow_exception(e);
}

void Members::quiesce() {
  for (size_t k = 1; k < busy_.size(); ++k) collect(k, true);
}

void Members::interrupt_chunks() {
  pausing_->store(true);
  quiesce();
  pausing_->store(false);
}

void Members::bring_to(int64_t n) {
  rethrow_chunk_error();
  for (size_t k = 1; k < trainers_.size(); ++k) {
    collect(k, true);
    rethrow_chunk_error();
    start_chunk(k, n);
  }
  Trainer& first = *trainers_[0];
  while (!first.done() && first.interactions() < n) {
    first.step();
    queued_[0].insert(queued_[0].end(), first.recent().begin(), first.recent().end());
  }
  reached_[0] = first.interactions();
  quiesce();
  rethrow_chunk_error();
}

void Members::sync() {
  if (!started()) return;  // never stepped: every member where it was loaded
  for (size_t k = 1; k < trainers_.size(); ++k) collect(k, true);
  int64_t n = 0;
  for (const auto& m : trainers_) n = std::max(n, m->interactions());
  bring_to(n);
}

void Members::step(int64_t meet, int64_t lead) {
  if (!started()) start();
  const size_t members = trainers_.size();
  Trainer& first = *trainers_[0];
  if (!first.done()) {
    for (size_t k = 1; k < members; ++k) {
      collect(k, false);
      start_chunk(k, std::min(meet, first.interactions() + lead));
    }
    first.step();
    queued_[0].insert(queued_[0].end(), first.recent().begin(), first.recent().end());
    reached_[0] = first.interactions();
    for (size_t k = 1; k < members; ++k) collect(k, false);
  }
  rethrow_chunk_error();
  const int64_t n = first.interactions();
  // At a meeting point, or the end (train.members > 1 trains train.steps,
  // the same count for every member: validate()), every member is at n.
  if (members > 1 && (n >= meet || first.done())) bring_to(n);
}

std::vector<EpisodeRow> Members::take_rows() {
  std::vector<EpisodeRow> out;
  if (!started()) return out;
  // Rows of the steps every member has made (a member that is done has made
  // all of its own), ordered as lockstep would write them: by step, and
  // within a step member 1's, then member 2's.
  int64_t upto = INT64_MAX;
  for (size_t k = 0; k < trainers_.size(); ++k)
    if (busy_[k] || !trainers_[k]->done()) upto = std::min(upto, reached_[k]);
  for (auto& q : queued_) {
    auto cut =
        std::find_if(q.begin(), q.end(), [upto](const EpisodeRow& r) { return r.step > upto; });
    out.insert(out.end(), q.begin(), cut);
    q.erase(q.begin(), cut);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const EpisodeRow& a, const EpisodeRow& b) { return a.step < b.step; });
  return out;
}

}  // namespace rodcarry
