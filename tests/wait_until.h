#pragma once
// A wait on a condition with a deadline, for the tests that watch another
// thread or process: `condition` is checked every millisecond (there is no
// event to block on) until it holds or `seconds` have passed; whether it
// holds. A condition with an effect (a waitpid that reaps) keeps what it saw.
#include <chrono>
#include <thread>

namespace rodcarry::test_util {

template <class F>
bool wait_until(F&& condition, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace rodcarry::test_util
