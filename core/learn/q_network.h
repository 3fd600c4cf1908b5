#pragma once
// The Q-network (docs/design.md §4): MLP 18 → 256 → 256 → |A| with ReLU, or
// with the dueling head 256 → (V, A₁…A_|A|), Q = V + A − mean A.
#include <torch/torch.h>

#include <cstdint>
#include <optional>

#include "core/sim/config.h"

namespace rodcarry {

// Width of both hidden layers (the paper's 256).
constexpr int kHidden = 256;

// Inputs of the first layer for an encoding: 18, or 21 with (cos, sin) of
// the three angles (observation columns 2, 8 and 14) in place of the angles.
int network_inputs(int obs_size, InputEncoding input);

struct QNetworkImpl : torch::nn::Module {
  QNetworkImpl(int obs_size, int actions, int hidden = kHidden,
               InputEncoding input = InputEncoding::Raw, QHead head = QHead::Plain);
  // x: n × obs_size observations, as the env gives them.
  torch::Tensor forward(torch::Tensor x);

  InputEncoding input;
  QHead head;
  torch::Tensor plain_cols, angle_cols;  // for SinCos: the columns kept as they are, and the angles
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  torch::nn::Linear out{nullptr};                        // plain: hidden → |A|
  torch::nn::Linear value{nullptr}, advantage{nullptr};  // dueling: hidden → 1 and hidden → |A|
};
TORCH_MODULE(QNetwork);

// Makes a QNetwork: every network in rodcarry is made here, not by QNetwork's
// constructor. Its initializers draw from LibTorch's one process-wide
// generator, so two threads making networks at once (a sweep's jobs, the
// app's training beside a model it loads) would take each other's draws and a
// seed would no longer fix a training's first weights. This holds one lock
// while it seeds that generator with `seed` (when given) and draws the
// weights: the same seed gives the same network in any company.
QNetwork make_network(int obs_size, int actions, int hidden, InputEncoding input, QHead head,
                      std::optional<uint64_t> seed = std::nullopt);

}  // namespace rodcarry
