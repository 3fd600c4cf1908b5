#pragma once
// The Q-network (docs/design.md §4): MLP 18 → 256 → 256 → |A| with ReLU.
#include <torch/torch.h>

#include "core/sim/config.h"

namespace rodcarry {

// Width of both hidden layers (the paper's 256).
constexpr int kHidden = 256;

struct QNetworkImpl : torch::nn::Module {
  QNetworkImpl(int obs_size, int actions, int hidden = kHidden);
  torch::Tensor forward(torch::Tensor x);

  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
};
TORCH_MODULE(QNetwork);

}  // namespace rodcarry
