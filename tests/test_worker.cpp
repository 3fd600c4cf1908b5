// core/learn/worker: one job at a time on its own thread; exceptions travel
// back to wait().
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>

#include "core/learn/worker.h"

using namespace rodcarry;

TEST(Worker, RunsEachJobOnItsOwnThreadAndWaitReturnsWhenItEnds) {
  Worker worker;
  std::thread::id job_thread;
  int runs = 0;
  for (int i = 0; i < 50; ++i) {
    worker.run([&] {
      job_thread = std::this_thread::get_id();
      ++runs;
    });
    worker.wait();
    EXPECT_TRUE(worker.finished());
  }
  EXPECT_EQ(runs, 50);
  EXPECT_NE(job_thread, std::this_thread::get_id());
}

TEST(Worker, FinishedIsFalseWhileTheJobRuns) {
  Worker worker;
  std::atomic<bool> release{false}, started{false};
  worker.run([&] {
    started = true;
    while (!release) std::this_thread::yield();
  });
  while (!started) std::this_thread::yield();
  EXPECT_FALSE(worker.finished());
  release = true;
  worker.wait();
  EXPECT_TRUE(worker.finished());
}

TEST(Worker, AnExceptionOfTheJobIsRethrownByWaitAndTheWorkerGoesOn) {
  Worker worker;
  worker.run([] { throw std::runtime_error("member 2 diverged"); });
  try {
    worker.wait();
    FAIL() << "wait() did not rethrow";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "member 2 diverged");
  }
  int ran = 0;
  worker.run([&] { ran = 1; });
  worker.wait();  // the error was consumed: this one succeeds
  EXPECT_EQ(ran, 1);
}
