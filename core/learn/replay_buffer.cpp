#include "core/learn/replay_buffer.h"

#include <algorithm>
#include <cmath>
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
      action_(size_t(capacity)),
      is_marked_(size_t(capacity), 0) {}

int64_t ReplayBuffer::push(const float* obs, int action, float reward, const float* next_obs,
                           float discount) {
  const size_t at = size_t(next_);
  is_marked_[at] = 0;  // a mark of what this slot held is stale from now
  std::copy(obs, obs + obs_size_, obs_.begin() + at * obs_size_);
  std::copy(next_obs, next_obs + obs_size_, next_obs_.begin() + at * obs_size_);
  action_[at] = action;
  reward_[at] = reward;
  discount_[at] = discount;
  if (alpha_ > 0) set_leaf(at, std::pow(max_priority_, alpha_));
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  return pushed_++;
}

void ReplayBuffer::drop_overwritten() {
  marks_.erase(
      std::remove_if(marks_.begin(), marks_.end(), [this](int64_t q) { return !stored(q); }),
      marks_.end());
}

void ReplayBuffer::mark(int64_t seq) {
  if (!stored(seq)) return;
  const size_t slot = size_t(seq % capacity_);
  if (is_marked_[slot]) return;
  is_marked_[slot] = 1;
  // Overwritten marks are dropped when sampling meets them, and all at once
  // whenever the list has doubled, so it stays within twice the live ones.
  if (marks_.size() >= compact_at_) {
    drop_overwritten();
    compact_at_ = std::max<size_t>(1024, 2 * marks_.size());
  }
  marks_.push_back(seq);
}

int64_t ReplayBuffer::marked() {
  drop_overwritten();
  return int64_t(marks_.size());
}

namespace {
// Version 02 adds the marks after the transitions; 01 (no marks) still loads.
// A prioritized memory writes 03: 02 followed by the largest priority so far
// and each stored slot's p^α.
constexpr char kMagic[8] = {'R', 'C', 'R', 'B', 'U', 'F', '0', '2'};
constexpr char kMagic01[8] = {'R', 'C', 'R', 'B', 'U', 'F', '0', '1'};
constexpr char kMagic03[8] = {'R', 'C', 'R', 'B', 'U', 'F', '0', '3'};
template <class T>
void put(std::string& out, const T* p, size_t n) {
  out.append(reinterpret_cast<const char*>(p), sizeof(T) * n);
}
template <class T>
bool take(const std::string& in, size_t& at, T* p, size_t n) {
  if (in.size() - at < sizeof(T) * n) return false;
  if (n == 0) return true;  // p may be an empty vector's null data(): no memcpy
  std::memcpy(p, in.data() + at, sizeof(T) * n);
  at += sizeof(T) * n;
  return true;
}
}  // namespace

std::string ReplayBuffer::save() const {
  std::string out(alpha_ > 0 ? kMagic03 : kMagic, sizeof kMagic);
  const int64_t head[5] = {capacity_, obs_size_, next_, size_, pushed_};
  put(out, head, 5);
  const size_t n = size_t(size_);
  put(out, obs_.data(), n * obs_size_);
  put(out, next_obs_.data(), n * obs_size_);
  put(out, reward_.data(), n);
  put(out, discount_.data(), n);
  put(out, action_.data(), n);
  std::vector<int64_t> live;
  for (int64_t q : marks_)
    if (stored(q)) live.push_back(q);
  const int64_t count = int64_t(live.size());
  put(out, &count, 1);
  put(out, live.data(), live.size());
  if (alpha_ > 0) {
    put(out, &max_priority_, 1);
    put(out, tree_.data() + leaves_, n);
  }
  return out;
}

void ReplayBuffer::load(const std::string& in) {
  size_t at = sizeof kMagic;
  int64_t head[5];
  const bool v01 =
      in.size() >= sizeof kMagic && std::memcmp(in.data(), kMagic01, sizeof kMagic) == 0;
  const bool v03 =
      in.size() >= sizeof kMagic && std::memcmp(in.data(), kMagic03, sizeof kMagic) == 0;
  const bool v02 =
      v03 || (in.size() >= sizeof kMagic && std::memcmp(in.data(), kMagic, sizeof kMagic) == 0);
  if (!(v01 || v02) || !take(in, at, head, 5))
    throw InputError("the replay memory file is not one (damaged or of another version)");
  if (head[0] != capacity_ || head[1] != obs_size_ || head[3] < 0 || head[3] > capacity_ ||
      head[2] < 0 || head[2] >= capacity_ || head[4] < head[3])
    throw InputError("the replay memory file is of another capacity or observation size");
  const size_t n = size_t(head[3]);
  const size_t body = n * (2 * size_t(obs_size_) * 4 + 4 + 4 + 8);
  if (in.size() - at < body || (v01 && in.size() - at != body))
    throw InputError("the replay memory file is truncated");
  take(in, at, obs_.data(), n * obs_size_);
  take(in, at, next_obs_.data(), n * obs_size_);
  take(in, at, reward_.data(), n);
  take(in, at, discount_.data(), n);
  take(in, at, action_.data(), n);
  std::vector<int64_t> marks;
  if (v02) {
    int64_t count = -1;
    const size_t tail = v03 ? 8 + n * 8 : 0;  // the priorities after the marks
    if (!take(in, at, &count, 1) || count < 0 || count > head[3] ||
        in.size() - at != size_t(count) * 8 + tail)
      throw InputError("the replay memory file is truncated");
    marks.resize(size_t(count));
    take(in, at, marks.data(), marks.size());
  }
  std::vector<double> priorities(
      n, 1.0);  // without them in the file, every transition starts at p = 1
  double max_priority = 1;
  if (v03) {
    take(in, at, &max_priority, 1);
    take(in, at, priorities.data(), n);
    const bool sane = std::isfinite(max_priority) && max_priority > 0 &&
                      std::all_of(priorities.begin(), priorities.end(),
                                  [](double v) { return std::isfinite(v) && v > 0; });
    if (!sane) throw InputError("the replay memory file's priorities are damaged");
  }
  next_ = head[2];
  size_ = head[3];
  pushed_ = head[4];
  std::fill(is_marked_.begin(), is_marked_.end(), 0);
  marks_.clear();
  for (int64_t q : marks) {
    if (!stored(q) || is_marked_[size_t(q % capacity_)])
      throw InputError("the replay memory file's marks are not of stored transitions");
    is_marked_[size_t(q % capacity_)] = 1;
    marks_.push_back(q);
  }
  compact_at_ = std::max<size_t>(1024, 2 * marks_.size());
  if (alpha_ > 0) {
    std::fill(tree_.begin(), tree_.end(), 0.0);
    max_priority_ = max_priority;
    std::copy(priorities.begin(), priorities.end(), tree_.begin() + ptrdiff_t(leaves_));
    rebuild_sums();
  }
}

void ReplayBuffer::rebuild_sums() {
  for (size_t k = leaves_ - 1; k >= 1; --k) tree_[k] = tree_[2 * k] + tree_[2 * k + 1];
}

void ReplayBuffer::sample(int batch, Rng& rng, TransitionBatch& out, int marked) {
  resize(batch, out);
  const int uniform = batch - std::clamp(marked, 0, batch);
  for (int b = 0; b < batch; ++b) {
    size_t i = 0;
    if (b < uniform) {
      i = size_t(rng.next() % uint64_t(size_));
    } else {
      // A marked transition; an overwritten mark met here is dropped (swapped
      // with the last) and another drawn.
      int64_t seq = -1;
      while (!marks_.empty()) {
        const size_t k = size_t(rng.next() % uint64_t(marks_.size()));
        if (stored(marks_[k])) {
          seq = marks_[k];
          break;
        }
        marks_[k] = marks_.back();
        marks_.pop_back();
      }
      i = seq >= 0 ? size_t(seq % capacity_) : size_t(rng.next() % uint64_t(size_));
    }
    copy_out(i, b, out);
  }
  out.slot.clear();
  out.weight.clear();
}

void ReplayBuffer::resize(int batch, TransitionBatch& out) const {
  out.size = batch;
  out.obs.resize(size_t(batch) * obs_size_);
  out.next_obs.resize(size_t(batch) * obs_size_);
  out.reward.resize(batch);
  out.discount.resize(batch);
  out.action.resize(batch);
}

void ReplayBuffer::copy_out(size_t i, int b, TransitionBatch& out) const {
  std::copy_n(obs_.begin() + i * obs_size_, obs_size_, out.obs.begin() + size_t(b) * obs_size_);
  std::copy_n(next_obs_.begin() + i * obs_size_, obs_size_,
              out.next_obs.begin() + size_t(b) * obs_size_);
  out.reward[b] = reward_[i];
  out.discount[b] = discount_[i];
  out.action[b] = action_[i];
}

void ReplayBuffer::enable_priorities(double alpha) {
  alpha_ = alpha;
  max_priority_ = 1;
  leaves_ = 1;
  while (leaves_ < size_t(capacity_)) leaves_ *= 2;
  tree_.assign(2 * leaves_, 0.0);
  for (size_t i = 0; i < size_t(size_); ++i)
    tree_[leaves_ + i] = 1.0;  // what is stored starts at p = 1
  rebuild_sums();
}

void ReplayBuffer::set_leaf(size_t slot, double value) {
  size_t k = leaves_ + slot;
  tree_[k] = value;
  for (k /= 2; k >= 1; k /= 2) tree_[k] = tree_[2 * k] + tree_[2 * k + 1];
}

void ReplayBuffer::sample_prioritized(int batch, double beta, Rng& rng, TransitionBatch& out) {
  resize(batch, out);
  out.slot.resize(batch);
  out.weight.resize(batch);
  const double total = tree_[1];
  float largest = 0;
  for (int b = 0; b < batch; ++b) {
    double u = (b + rng.uniform()) * total / batch;
    size_t k = 1;
    while (k < leaves_) {
      if (u < tree_[2 * k] || tree_[2 * k + 1] <= 0) {
        k = 2 * k;
      } else {
        u -= tree_[2 * k];
        k = 2 * k + 1;
      }
    }
    size_t i = k - leaves_;
    if (i >= size_t(size_) || tree_[k] <= 0)
      i = size_t(rng.next() % uint64_t(size_));  // rounding at the edge
    copy_out(i, b, out);
    out.slot[b] = int64_t(i);
    const double p = tree_[leaves_ + i] / total;
    out.weight[b] = float(std::pow(double(size_) * p, -beta));
    largest = std::max(largest, out.weight[b]);
  }
  for (float& w : out.weight) w /= largest;
}

void ReplayBuffer::set_priorities(const std::vector<int64_t>& slots,
                                  const std::vector<float>& td_errors) {
  for (size_t b = 0; b < slots.size(); ++b) {
    const double p = std::abs(double(td_errors[b])) + 1e-3;
    max_priority_ = std::max(max_priority_, p);
    set_leaf(size_t(slots[b]), std::pow(p, alpha_));
  }
}

}  // namespace rodcarry
