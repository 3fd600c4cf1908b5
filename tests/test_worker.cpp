// core/learn/worker: one job at a time on its own thread; exceptions travel
// back to wait(). Each test runs on a worker that sleeps between jobs and on
// one that polls for them first (a training's second network's).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/learn/worker.h"

using namespace rodcarry;

namespace {
class WorkerTest : public ::testing::TestWithParam<int> {
 protected:
  // Polls for up to GetParam() µs before it sleeps.
  Worker worker{1, std::chrono::microseconds(GetParam())};
};
}  // namespace

TEST_P(WorkerTest, RunsEachJobOnItsOwnThreadAndWaitReturnsWhenItEnds) {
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

TEST_P(WorkerTest, FinishedIsFalseWhileTheJobRuns) {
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

TEST_P(WorkerTest, AnExceptionOfTheJobIsRethrownByWaitAndTheWorkerGoesOn) {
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

TEST_P(WorkerTest, AJobLongerThanThePollIsWaitedForAndOneAfterALongIdleStarts) {
  // wait() polls for the end, then sleeps until it; the thread polls for the
  // next job, then sleeps until run() wakes it. Both past the poll's end: the
  // job is released 20 ms after it starts, and wait() must not return first.
  std::atomic<bool> release{false};
  std::atomic<int> ran{0};
  worker.run([&] {
    while (!release) std::this_thread::yield();
    ran = 1;
  });
  std::thread releaser([&] {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
    while (std::chrono::steady_clock::now() < until) std::this_thread::yield();
    release = true;
  });
  worker.wait();
  EXPECT_EQ(ran, 1) << "wait() returned before the job ended";
  releaser.join();
  const auto idle_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
  while (std::chrono::steady_clock::now() < idle_until) std::this_thread::yield();
  worker.run([&] { ran = 2; });
  worker.wait();
  EXPECT_EQ(ran, 2);
}

INSTANTIATE_TEST_SUITE_P(SleepsOrPolls, WorkerTest, ::testing::Values(0, 2000),
                         [](const auto& info) {
                           return info.param == 0
                                      ? std::string("Sleeps")
                                      : std::string("Polls") + std::to_string(info.param) + "us";
                         });
