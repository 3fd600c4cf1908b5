#pragma once
// A wait with a deadline on a state that no event announces (a thread
// blocked in a system call, another thread's first beat): `condition` is
// checked over and over, the core given up between checks, until it holds
// or `seconds` have passed; whether it holds. Where there is an event (a
// pipe, a child's stop or exit), block on it instead.
#include <chrono>
#include <thread>

namespace rodcarry::test_util {

template <class F>
bool wait_until(F&& condition, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

}  // namespace rodcarry::test_util
