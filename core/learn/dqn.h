#pragma once
// Double DQN (docs/design.md §4): an online and a target Q-network, Adam, and the
// update y = G + discount · Q_target(s', argmax_a Q_online(s', a)), where the
// replay memory stores discount = γⁿ (1 − terminal): a truncated step
// bootstraps, success and wall contact do not.
#include <torch/torch.h>

#include <string>

#include "core/learn/q_network.h"
#include "core/learn/replay_buffer.h"

namespace rodcarry {

struct DqnConfig {
  int obs_size = kObsSize;
  int actions = 4;
  int hidden = kHidden;
  InputEncoding input = InputEncoding::Raw;
  QHead head = QHead::Plain;
  double lr = 3e-4;                            // Adam learning rate
  Loss loss = Loss::Huber;                     // Huber (smooth L1) or MSE
  double grad_clip = 10.0;                     // max gradient norm; 0 disables
  TargetUpdate target = TargetUpdate::Polyak;  // soft every update, or a hard copy every period
  double tau = 0.005;                          // Polyak factor
  int target_period = 8000;                    // updates between hard copies
  double average_tau = 0;  // factor of the averaged network's update (0: no averaged network)
};

class DoubleDqn {
 public:
  // The online network's initial weights come from torch's global generator
  // seeded with `seed` (make_network), so a learner built beside other
  // threads that make networks (a sweep's jobs, a model loaded in the app)
  // gets the same weights as one built alone.
  DoubleDqn(const DqnConfig& config, uint64_t seed);

  // One gradient step on a batch; returns the TD loss. A batch with weights
  // (prioritized replay) weights each sample's loss and leaves the samples'
  // |TD errors| in td_errors().
  float update(const TransitionBatch& batch);
  const std::vector<float>& td_errors() const { return td_errors_; }
  // The Double DQN targets of a batch (no gradient), for tests and update().
  torch::Tensor td_target(const TransitionBatch& batch);

  // Q-values of n observations (no gradient): n × actions, row-major.
  void q_values(const float* obs, int n, float* out);

  QNetwork& online() { return online_; }
  // The exponential moving average of the online network's weights, updated
  // after every gradient step with factor max(average_tau, 1/updates) (so it
  // starts as the plain mean of the weights so far). It is the model that is
  // saved and evaluated; the online network keeps acting during training.
  // Without averaging (average_tau = 0) it is the online network itself.
  QNetwork& model() { return cfg_.average_tau > 0 ? average_ : online_; }
  bool averaging() const { return cfg_.average_tau > 0; }
  QNetwork& target() { return target_; }
  torch::optim::Adam& optimizer() { return *opt_; }
  int64_t updates() const { return updates_; }
  void set_updates(int64_t u) { updates_ = u; }
  const DqnConfig& config() const { return cfg_; }
  void sync_target();
  // Sets Adam's learning rate (for a schedule).
  void set_lr(double lr);

 private:
  DqnConfig cfg_;
  QNetwork online_{nullptr}, target_{nullptr}, average_{nullptr};
  std::unique_ptr<torch::optim::Adam> opt_;
  int64_t updates_ = 0;
  std::vector<float> td_errors_;
};

// Limits OpenBLAS (Debian's BLAS behind LibTorch) to the calling process's one
// thread. Its thread count changes the rounding of matrix products, so a
// training pinned to one thread gives the same numbers on any machine, alone,
// beside others in a sweep or in the app. No-op without OpenBLAS.
void pin_blas_threads();

// The BLAS behind LibTorch: "OpenBLAS " and the core type whose kernels it
// runs ("Cooperlake", "Haswell", ...), followed by " (OPENBLAS_CORETYPE=value)"
// while that variable is set (OpenBLAS reads it when it loads, in place of its
// own look at the CPU); "a BLAS other than OpenBLAS" without OpenBLAS. The
// kernels set how fast a gradient update is (docs/learning.md, "Time"), so
// `bench learner` and the machine line of reports name them.
std::string blas_kernel();

// Copies parameters of one network into another of the same shape.
void copy_parameters(QNetwork& from, QNetwork& to);

}  // namespace rodcarry
