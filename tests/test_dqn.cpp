#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/learn/dqn.h"
#include "core/learn/replay_buffer.h"
#include "core/sim/error.h"

using namespace rodcarry;

namespace {
constexpr int kObs = 18;

// One transition with a one-hot state (index s) into the batch.
void add(TransitionBatch& b, int s, int a, float r, int s2, float discount) {
  std::vector<float> o(kObs, 0.f), o2(kObs, 0.f);
  o[s] = 1;
  o2[s2] = 1;
  b.obs.insert(b.obs.end(), o.begin(), o.end());
  b.next_obs.insert(b.next_obs.end(), o2.begin(), o2.end());
  b.action.push_back(a);
  b.reward.push_back(r);
  b.discount.push_back(discount);
  ++b.size;
}

float q(DoubleDqn& dqn, int s, int a) {
  std::vector<float> o(kObs, 0.f), out(4);
  o[s] = 1;
  dqn.q_values(o.data(), 1, out.data());
  return out[a];
}
}  // namespace

namespace {
// State A (0): action 0 ends with +1; action 1 moves to B for 0.
// State B (1): action 0 ends with +2; action 1 ends with -1.
// With γ = 0.9: Q(B,0) = 2, Q(B,1) = -1, Q(A,0) = 1, Q(A,1) = 1.8.
void expect_tiny_mdp_learned(QHead head) {
  DqnConfig cfg;
  cfg.hidden = 32;
  cfg.head = head;
  cfg.lr = 3e-3;
  cfg.loss = Loss::Mse;
  cfg.target = TargetUpdate::Hard;
  cfg.target_period = 50;
  DoubleDqn dqn(cfg, 1);
  TransitionBatch b;
  add(b, 0, 0, 1.f, 2, 0.f);
  add(b, 0, 1, 0.f, 1, 0.9f);
  add(b, 1, 0, 2.f, 2, 0.f);
  add(b, 1, 1, -1.f, 2, 0.f);
  for (int i = 0; i < 3000; ++i) dqn.update(b);
  EXPECT_NEAR(q(dqn, 1, 0), 2.0, 0.05);
  EXPECT_NEAR(q(dqn, 1, 1), -1.0, 0.05);
  EXPECT_NEAR(q(dqn, 0, 0), 1.0, 0.05);
  EXPECT_NEAR(q(dqn, 0, 1), 1.8, 0.05);
}
}  // namespace

TEST(Dqn, ConvergesToTheKnownQValuesOfATinyMdp) { expect_tiny_mdp_learned(QHead::Plain); }

TEST(Dqn, DuelingHeadIsTheValuePlusTheCentredAdvantageAndLearnsTheSameValues) {
  torch::manual_seed(3);
  QNetwork net(kObs, 16, 64, InputEncoding::Raw, QHead::Dueling);
  std::vector<std::string> names;
  for (const auto& p : net->named_parameters()) names.push_back(p.key());
  EXPECT_EQ(names, (std::vector<std::string>{"fc1.weight", "fc1.bias", "fc2.weight", "fc2.bias",
                                             "value.weight", "value.bias", "advantage.weight",
                                             "advantage.bias"}));
  {
    torch::NoGradGuard g;
    const torch::Tensor x = torch::randn({5, kObs});
    const torch::Tensor h = torch::relu(net->fc2->forward(torch::relu(net->fc1->forward(x))));
    const torch::Tensor v = net->value->forward(h), a = net->advantage->forward(h);
    const torch::Tensor q = net->forward(x);
    ASSERT_EQ(q.sizes(), (std::vector<int64_t>{5, 16}));
    EXPECT_TRUE(torch::allclose(q, v + a - a.mean(1, true), 1e-5, 1e-6));
    // Each row's mean Q is the state value, and the greedy action is A's argmax.
    EXPECT_TRUE(torch::allclose(q.mean(1, true), v, 1e-5, 1e-5));
    EXPECT_TRUE(torch::equal(q.argmax(1), a.argmax(1)));
  }
  expect_tiny_mdp_learned(QHead::Dueling);
}

TEST(Dqn, TargetUsesTheOnlineArgmaxAndTheTargetValue) {
  DqnConfig cfg;
  cfg.hidden = 8;
  DoubleDqn dqn(cfg, 2);
  // Make the target network differ from the online one.
  {
    torch::NoGradGuard g;
    for (auto& p : dqn.target()->parameters()) p.add_(torch::randn_like(p));
  }
  TransitionBatch b;
  for (int s = 0; s < 6; ++s) add(b, s, 0, 0.5f, s + 6, 0.99f);
  const torch::Tensor y = dqn.td_target(b);
  torch::NoGradGuard g;
  const torch::Tensor next = torch::from_blob(b.next_obs.data(), {b.size, kObs});
  const torch::Tensor a_star = dqn.online()->forward(next).argmax(1, true);
  const torch::Tensor expect =
      0.5 + 0.99 * dqn.target()->forward(next).gather(1, a_star).squeeze(1);
  EXPECT_TRUE(torch::allclose(y, expect));
  // And it is not the plain DQN max over the target network, here.
  const torch::Tensor plain = 0.5 + 0.99 * std::get<0>(dqn.target()->forward(next).max(1));
  EXPECT_FALSE(torch::allclose(y, plain));
}

TEST(Dqn, TerminalStepsDoNotBootstrapAndTruncatedOnesDo) {
  DqnConfig cfg;
  cfg.hidden = 8;
  DoubleDqn dqn(cfg, 3);
  TransitionBatch b;
  add(b, 0, 0, -100.f, 3, 0.f);   // wall contact: terminal
  add(b, 0, 0, -0.1f, 3, 0.99f);  // horizon reached: truncated, bootstraps
  const torch::Tensor y = dqn.td_target(b);
  EXPECT_FLOAT_EQ(y[0].item<float>(), -100.f);
  std::vector<float> o(kObs, 0.f), qv(4);
  o[3] = 1;
  dqn.q_values(o.data(), 1, qv.data());
  const int best = int(std::max_element(qv.begin(), qv.end()) - qv.begin());
  std::vector<float> qt(4);
  {
    torch::NoGradGuard g;
    auto t = dqn.target()->forward(torch::from_blob(o.data(), {1, kObs}));
    qt[best] = t[0][best].item<float>();
  }
  EXPECT_NEAR(y[1].item<float>(), -0.1f + 0.99f * qt[best], 1e-5);
}

TEST(Dqn, AveragedNetworkIsTheMeanThenTheMovingAverageOfTheOnlineWeights) {
  DqnConfig cfg;
  cfg.hidden = 16;
  cfg.lr = 1e-2;
  cfg.average_tau = 0.25;  // factor max(0.25, 1/k): the plain mean for 4 updates, then EMA
  DoubleDqn dqn(cfg, 5);
  ASSERT_TRUE(dqn.averaging());
  TransitionBatch b;
  add(b, 0, 0, 1.f, 0, 0.f);
  add(b, 1, 1, -1.f, 2, 0.9f);
  std::vector<std::vector<torch::Tensor>> online;  // after each update
  for (int k = 0; k < 6; ++k) {
    dqn.update(b);
    online.emplace_back();
    for (auto& p : dqn.online()->parameters()) online.back().push_back(p.detach().clone());
  }
  auto avg = dqn.model()->parameters();
  for (size_t i = 0; i < avg.size(); ++i) {
    torch::Tensor want = (online[0][i] + online[1][i] + online[2][i] + online[3][i]) / 4;
    want = want * 0.75 + online[4][i] * 0.25;
    want = want * 0.75 + online[5][i] * 0.25;
    EXPECT_TRUE(torch::allclose(avg[i], want, 1e-5, 1e-6)) << "parameter " << i;
    EXPECT_FALSE(torch::allclose(avg[i], online[5][i], 1e-5, 1e-6)) << "parameter " << i;
  }
  // Without averaging the model is the online network itself.
  DoubleDqn plain(DqnConfig{}, 5);
  EXPECT_FALSE(plain.averaging());
  EXPECT_EQ(plain.model().get(), plain.online().get());
}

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
