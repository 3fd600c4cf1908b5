#include "core/learn/worker.h"

#include <torch/torch.h>

namespace rodcarry {

namespace {
// A hint to the core that this is a busy-wait loop (x86's PAUSE).
inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

Worker::Worker(int torch_threads, std::chrono::microseconds spin)
    : spin_(spin), thread_([this, torch_threads] { loop(torch_threads); }) {}

Worker::~Worker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Worker::run(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = std::move(job);
    busy_ = true;
  }
  cv_.notify_all();
}

void Worker::poll_until(bool value) const {
  if (spin_.count() <= 0) return;
  const auto until = std::chrono::steady_clock::now() + spin_;
  while (busy_.load(std::memory_order_acquire) != value) {
    for (int i = 0; i < 16; ++i) relax();
    if (std::chrono::steady_clock::now() >= until) return;
  }
}

void Worker::wait() {
  poll_until(false);
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
  if (error_) {
    auto e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

bool Worker::finished() {
  std::lock_guard<std::mutex> lock(mutex_);
  return !busy_;
}

void Worker::loop(int torch_threads) {
  torch::set_num_threads(torch_threads);
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (!busy_ && !quit_ && spin_.count() > 0) {
      lock.unlock();
      poll_until(true);
      lock.lock();
    }
    cv_.wait(lock, [this] { return quit_ || busy_; });
    if (quit_) return;
    auto job = std::move(job_);
    lock.unlock();
    std::exception_ptr error;
    try {
      job();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    cv_.notify_all();
  }
}

}  // namespace rodcarry
