#include "core/learn/snapshot.h"

#include <algorithm>

namespace rodcarry {

const char* activity_name(Activity a) {
  switch (a) {
    case Activity::Idle:
      return "idle";
    case Activity::Watching:
      return "watching";
    case Activity::Training:
      return "training";
    case Activity::Paused:
      return "paused";
  }
  return "?";
}

const char* map_kind_name(MapKind k) {
  switch (k) {
    case MapKind::None:
      return "none";
    case MapKind::Robot1:
      return "max-Q robot 1";
    case MapKind::Robot2:
      return "max-Q robot 2";
    case MapKind::DeltaQ:
      return "ΔQ";
    case MapKind::Action:
      return "greedy actions of robot 1";
    case MapKind::Action2:
      return "greedy actions of robot 2";
  }
  return "?";
}

float history_value(const HistoryPoint& p, HistoryField f) {
  switch (f) {
    case HistoryField::AvgReturn:
      return p.avg_return;
    case HistoryField::Success100:
      return p.success100;
    case HistoryField::Loss:
      return p.loss;
    case HistoryField::Epsilon:
      return p.epsilon;
    case HistoryField::DeltaQ:
      return p.delta_q;
  }
  return 0;
}

namespace {
void add(History::Range& r, float v) {
  if (!(v == v)) return;  // NaN (ΔQ of the centralized learner) is a gap, not a value
  if (r.count == 0) r.min = r.max = v;
  r.min = std::min(r.min, v);
  r.max = std::max(r.max, v);
  r.sum += v;
  ++r.count;
}
void merge(History::Range& r, const History::Range& o) {
  if (o.count == 0) return;
  if (r.count == 0) {
    r = o;
    return;
  }
  r.min = std::min(r.min, o.min);
  r.max = std::max(r.max, o.max);
  r.sum += o.sum;
  r.count += o.count;
}
}  // namespace

void History::push(const HistoryPoint& p) {
  tail_.push_back(p);
  if (tail_.size() < kChunk) return;
  auto chunk = std::make_shared<Chunk>();
  std::copy(tail_.begin(), tail_.end(), chunk->points.begin());
  for (int f = 0; f < 5; ++f)
    for (const auto& q : tail_) add(chunk->summary[size_t(f)], history_value(q, HistoryField(f)));
  auto grown = std::make_shared<Chunks>(*sealed_);  // every kChunk episodes: O(chunks) pointers
  grown->push_back(std::move(chunk));
  sealed_ = std::move(grown);
  ++sealed_count_;
  tail_.clear();
}

void History::clear() {
  sealed_ = std::make_shared<const Chunks>();
  sealed_count_ = 0;
  tail_.clear();
}

const HistoryPoint& History::operator[](size_t i) const {
  const size_t c = i / kChunk;
  if (c < sealed_count_) return (*sealed_)[c]->points[i % kChunk];
  return tail_[i - sealed_count_ * kChunk];
}

History::Range History::range(HistoryField f, size_t i0, size_t i1) const {
  Range r;
  i1 = std::min(i1, size());
  size_t i = i0;
  while (i < i1) {
    const size_t c = i / kChunk;
    if (c < sealed_count_ && i % kChunk == 0 && i + kChunk <= i1) {
      merge(r, (*sealed_)[c]->summary[size_t(f)]);
      i += kChunk;
    } else {
      add(r, history_value((*this)[i], f));
      ++i;
    }
  }
  return r;
}

}  // namespace rodcarry
