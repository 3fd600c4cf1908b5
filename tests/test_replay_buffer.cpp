#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/learn/replay_buffer.h"
#include "core/sim/error.h"

using namespace rodcarry;

TEST(ReplayBuffer, MarkedShareIsDrawnFromMarkedTransitionsStillStored) {
  ReplayBuffer rb(10, 1);
  for (int i = 0; i < 10; ++i) {
    const float o = float(i);
    EXPECT_EQ(rb.push(&o, 0, float(i), &o, 1.f), i);
  }
  rb.mark(2);
  rb.mark(7);
  rb.mark(7);   // once only
  rb.mark(12);  // never pushed
  EXPECT_EQ(rb.marked(), 2);
  Rng rng(3);
  TransitionBatch b;
  rb.sample(100, rng, b, 25);
  int from_marks = 0;
  for (int k = 75; k < 100; ++k) {
    EXPECT_TRUE(b.reward[k] == 2.f || b.reward[k] == 7.f) << b.reward[k];
    ++from_marks;
  }
  EXPECT_EQ(from_marks, 25);
  EXPECT_GT(std::count_if(b.reward.begin(), b.reward.begin() + 75,
                          [](float r) { return r != 2.f && r != 7.f; }),
            50);
  // Overwriting slot 2 (sequence 12) drops its mark; a new mark of it counts.
  for (int i = 10; i < 13; ++i) {
    const float o = float(i);
    rb.push(&o, 0, float(i), &o, 1.f);
  }
  rb.mark(1);  // overwritten (sequence 11 holds its slot now)
  EXPECT_EQ(rb.marked(), 1);
  rb.sample(50, rng, b, 50);
  for (float r : b.reward) EXPECT_EQ(r, 7.f);
  rb.mark(12);
  // Saved and loaded with the marks; then only the marked ones are drawn.
  ReplayBuffer copy(10, 1);
  copy.load(rb.save());
  EXPECT_EQ(copy.marked(), 2);
  copy.sample(200, rng, b, 200);
  EXPECT_GT(std::count(b.reward.begin(), b.reward.end(), 12.f), 60);
  EXPECT_EQ(std::count(b.reward.begin(), b.reward.end(), 12.f) +
                std::count(b.reward.begin(), b.reward.end(), 7.f),
            200);
  // With no marks the marked share is drawn uniformly.
  ReplayBuffer plain(10, 1);
  for (int i = 0; i < 10; ++i) {
    const float o = float(i);
    plain.push(&o, 0, float(i), &o, 1.f);
  }
  plain.sample(200, rng, b, 100);
  EXPECT_GT(std::set<float>(b.reward.begin(), b.reward.end()).size(), 8u);
  // A file cut inside its marks is refused.
  std::string bytes = rb.save();
  bytes.pop_back();
  EXPECT_THROW(copy.load(bytes), InputError);
}

TEST(ReplayBuffer, RingOverwritesOldestAndSamplesStoredTransitions) {
  ReplayBuffer rb(3, 2);
  for (int i = 0; i < 5; ++i) {
    float o[2] = {float(i), 0}, o2[2] = {float(i) + 0.5f, 0};
    rb.push(o, i % 4, float(i), o2, 0.99f);
  }
  EXPECT_EQ(rb.size(), 3);
  EXPECT_EQ(rb.pushed(), 5);
  Rng rng(1);
  TransitionBatch b;
  rb.sample(200, rng, b);
  int seen[5] = {0, 0, 0, 0, 0};
  for (int k = 0; k < 200; ++k) {
    const int i = int(b.obs[k * 2]);
    ASSERT_GE(i, 2);  // 0 and 1 were overwritten
    EXPECT_FLOAT_EQ(b.reward[k], float(i));
    EXPECT_FLOAT_EQ(b.next_obs[k * 2], float(i) + 0.5f);
    EXPECT_EQ(b.action[k], i % 4);
    ++seen[i];
  }
  EXPECT_GT(seen[2], 30);
  EXPECT_GT(seen[3], 30);
  EXPECT_GT(seen[4], 30);
}

TEST(ReplayBuffer, PrioritizedDrawsFollowPrioritiesAndWeightsUndoThem) {
  ReplayBuffer rb(6, 1);
  for (int i = 0; i < 4; ++i) {
    const float o = float(i);
    rb.push(&o, 0, float(i), &o, 1.f);
  }
  rb.enable_priorities(1.0);  // what is stored starts at p = 1
  ASSERT_TRUE(rb.prioritized());
  // p = |TD error| + 0.001: transition 1 gets 3.001, 2 gets 0.001; 0 and 3 keep 1.
  rb.set_priorities({1, 2}, {3.f, 0.f});
  Rng rng(5);
  TransitionBatch b;
  int seen[6] = {0, 0, 0, 0, 0, 0};
  for (int round = 0; round < 50; ++round) {
    rb.sample_prioritized(100, 0.5, rng, b);
    ASSERT_EQ(b.slot.size(), 100u);
    for (int k = 0; k < 100; ++k) {
      EXPECT_EQ(b.reward[k], float(b.slot[k]));
      ++seen[b.slot[k]];
    }
  }
  // Expected shares 1 / 5.002, 3.001 / 5.002, 0.001 / 5.002, 1 / 5.002 of 5000.
  EXPECT_NEAR(seen[0], 1000, 120);
  EXPECT_NEAR(seen[1], 3000, 120);
  EXPECT_LE(seen[2], 10);
  EXPECT_NEAR(seen[3], 1000, 120);
  // Weights (N·P)^-β over the batch's largest: transition 1 against 0 is (3.001)^-0.5.
  rb.sample_prioritized(100, 0.5, rng, b);
  float w0 = 0, w1 = 0;
  for (int k = 0; k < 100; ++k) {
    if (b.slot[k] == 0) w0 = b.weight[k];
    if (b.slot[k] == 1) w1 = b.weight[k];
    EXPECT_LE(b.weight[k], 1.f);
  }
  ASSERT_GT(w0, 0.f);
  EXPECT_NEAR(w1 / w0, 1.0 / std::sqrt(3.001), 1e-4);
  // A new transition gets the largest priority so far (3.001), as often as transition 1.
  const float o = 4.f;
  rb.push(&o, 0, 4.f, &o, 1.f);
  std::fill(std::begin(seen), std::end(seen), 0);
  for (int round = 0; round < 50; ++round) {
    rb.sample_prioritized(100, 0.5, rng, b);
    for (int k = 0; k < 100; ++k) ++seen[b.slot[k]];
  }
  EXPECT_NEAR(seen[4], seen[1], 250);
  EXPECT_NEAR(seen[4], 5000 * 3.001 / 8.003, 150);
  // A uniform batch carries no weights.
  rb.sample(10, rng, b);
  EXPECT_TRUE(b.weight.empty());
}

// Found by fuzzing (tests/fuzz/corpus/trainer_state/memory0_bin, a real
// checkpoint's memory): a memory without marks, or without transitions, loads
// through empty copies (the UBSan build refused a memcpy to an empty vector's
// null data()) and comes back the same.
TEST(ReplayBuffer, MemoryWithoutMarksOrTransitionsSavesAndLoads) {
  ReplayBuffer rb(4, 2);
  for (int i = 0; i < 3; ++i) {
    float o[2] = {float(i), 1}, o2[2] = {float(i) + 0.5f, 1};
    rb.push(o, i % 4, float(i), o2, 0.99f);
  }
  ASSERT_EQ(rb.marked(), 0);
  ReplayBuffer copy(4, 2);
  copy.load(rb.save());
  EXPECT_EQ(copy.size(), 3);
  EXPECT_EQ(copy.pushed(), 3);
  EXPECT_EQ(copy.marked(), 0);
  EXPECT_EQ(copy.save(), rb.save());
  ReplayBuffer empty(4, 2), empty_copy(4, 2);
  empty_copy.load(empty.save());
  EXPECT_EQ(empty_copy.size(), 0);
  EXPECT_EQ(empty_copy.save(), empty.save());
}
