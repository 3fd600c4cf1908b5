#pragma once
// The Q-network of SPEC §2: MLP 18 → 256 → 256 → |A| with ReLU.
#include <torch/torch.h>

namespace rodcarry {

struct QNetworkImpl : torch::nn::Module {
  QNetworkImpl(int obs_size, int actions, int hidden = 256);
  torch::Tensor forward(torch::Tensor x);

  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
};
TORCH_MODULE(QNetwork);

}  // namespace rodcarry
