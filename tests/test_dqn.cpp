#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>
#include <thread>

#include "core/learn/dqn.h"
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

// Loading a model makes networks (and draws their initial weights) while a
// sweep's other job may be building its learners: a seed still gives the
// same first weights as when built alone.
TEST(Dqn, ASeedGivesTheSameFirstWeightsWhileAnotherThreadMakesNetworks) {
  DqnConfig cfg;
  cfg.hidden = 64;
  auto weights = [](DoubleDqn& d) {
    std::vector<torch::Tensor> w;
    for (const auto& p : d.model()->parameters()) w.push_back(p.detach().clone());
    return w;
  };
  DoubleDqn alone(cfg, 11);
  const auto want = weights(alone);
  std::atomic<bool> stop{false};
  std::atomic<int> made{0};
  std::thread loader([&] {
    while (!stop.load()) {
      make_network(kObs, 4, 64, InputEncoding::Raw, QHead::Plain);
      ++made;
    }
  });
  // The loader is making networks before the first build (one 30 s deadline for the whole test).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (made.load() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  // Builds until the loader has made 2000 more networks beside them (at least 20 builds).
  const int before = made.load();
  int same = 0, builds = 0;
  while ((builds < 20 || made.load() - before < 2000) &&
         std::chrono::steady_clock::now() < deadline) {
    DoubleDqn beside(cfg, 11);
    const auto got = weights(beside);
    bool equal = got.size() == want.size();
    for (size_t k = 0; equal && k < got.size(); ++k) equal = torch::equal(got[k], want[k]);
    same += equal;
    ++builds;
  }
  stop = true;
  loader.join();
  EXPECT_GE(made.load() - before, 2000) << "in " << builds << " builds";
  EXPECT_EQ(same, builds) << made.load() - before << " networks made beside " << builds
                          << " builds";
}

namespace {
// Puts OPENBLAS_CORETYPE back as it was when the test began, however it ends.
struct CoreTypeRestore {
  const char* at_start = std::getenv("OPENBLAS_CORETYPE");
  std::string saved = at_start ? at_start : "";
  bool was_set = at_start != nullptr;
  ~CoreTypeRestore() {
    if (was_set)
      setenv("OPENBLAS_CORETYPE", saved.c_str(), 1);
    else
      unsetenv("OPENBLAS_CORETYPE");
  }
};
}  // namespace

TEST(Dqn, BlasKernelNamesOpenBlasChoiceAndTheVariableThatForcedIt) {
  const CoreTypeRestore restore;
  ASSERT_EQ(unsetenv("OPENBLAS_CORETYPE"), 0);
  const std::string kernel = blas_kernel();
  // LibTorch here runs on Debian's OpenBLAS (scripts/packages.txt).
  ASSERT_EQ(kernel.rfind("OpenBLAS ", 0), 0u) << kernel;
  EXPECT_GT(kernel.size(), std::string("OpenBLAS ").size());
  EXPECT_EQ(kernel.find('('), std::string::npos) << kernel;
  // OpenBLAS read the variable when it loaded: a core it names is the one it runs.
  if (restore.saved == "Haswell" || restore.saved == "SkylakeX" || restore.saved == "Cooperlake") {
    EXPECT_EQ(kernel, "OpenBLAS " + restore.saved);
  }

  ASSERT_EQ(setenv("OPENBLAS_CORETYPE", "Haswell", 1), 0);
  EXPECT_EQ(blas_kernel(), kernel + " (OPENBLAS_CORETYPE=Haswell)");
  const std::string odd = std::string("a") + char(1) + "b";  // not printable in the middle
  ASSERT_EQ(setenv("OPENBLAS_CORETYPE", odd.c_str(), 1), 0);
  EXPECT_EQ(blas_kernel(), kernel + " (OPENBLAS_CORETYPE=a?b)");
  ASSERT_EQ(setenv("OPENBLAS_CORETYPE", std::string(100, 'x').c_str(), 1), 0);
  EXPECT_EQ(blas_kernel(), kernel + " (OPENBLAS_CORETYPE=" + std::string(32, 'x') + ")");
  ASSERT_EQ(setenv("OPENBLAS_CORETYPE", "", 1), 0);
  EXPECT_EQ(blas_kernel(), kernel);
}
