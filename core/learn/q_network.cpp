#include "core/learn/q_network.h"

namespace rodcarry {

QNetworkImpl::QNetworkImpl(int obs_size, int actions, int hidden)
    : fc1(register_module("fc1", torch::nn::Linear(obs_size, hidden))),
      fc2(register_module("fc2", torch::nn::Linear(hidden, hidden))),
      out(register_module("out", torch::nn::Linear(hidden, actions))) {}

torch::Tensor QNetworkImpl::forward(torch::Tensor x) {
  x = torch::relu(fc1->forward(x));
  x = torch::relu(fc2->forward(x));
  return out->forward(x);
}

}  // namespace rodcarry
