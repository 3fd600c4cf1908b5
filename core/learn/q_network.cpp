#include "core/learn/q_network.h"

#include <mutex>

namespace rodcarry {

int network_inputs(int obs_size, InputEncoding input) {
  return input == InputEncoding::SinCos ? obs_size + 3 : obs_size;
}

QNetworkImpl::QNetworkImpl(int obs_size, int actions, int hidden, InputEncoding input_encoding,
                           QHead q_head)
    : input(input_encoding),
      head(q_head),
      fc1(register_module("fc1",
                          torch::nn::Linear(network_inputs(obs_size, input_encoding), hidden))),
      fc2(register_module("fc2", torch::nn::Linear(hidden, hidden))) {
  if (head == QHead::Dueling) {
    value = register_module("value", torch::nn::Linear(hidden, 1));
    advantage = register_module("advantage", torch::nn::Linear(hidden, actions));
  } else {
    out = register_module("out", torch::nn::Linear(hidden, actions));
  }
  if (input == InputEncoding::SinCos) {
    std::vector<int64_t> plain, angles = {2, 8, 14};  // θ of self, rod, teammate
    for (int64_t k = 0; k < obs_size; ++k)
      if (k != 2 && k != 8 && k != 14) plain.push_back(k);
    plain_cols = torch::tensor(plain, torch::kInt64);
    angle_cols = torch::tensor(angles, torch::kInt64);
  }
}

torch::Tensor QNetworkImpl::forward(torch::Tensor x) {
  if (input == InputEncoding::SinCos) {
    const torch::Tensor a = x.index_select(1, angle_cols);
    x = torch::cat({x.index_select(1, plain_cols), torch::cos(a), torch::sin(a)}, 1);
  }
  x = torch::relu(fc1->forward(x));
  x = torch::relu(fc2->forward(x));
  if (head == QHead::Plain) return out->forward(x);
  // The mean advantage is taken out so that V and A are identifiable: the
  // argmax is A's, and V carries what the state is worth whatever is done.
  const torch::Tensor a = advantage->forward(x);
  return value->forward(x) + a - a.mean(1, /*keepdim=*/true);
}

QNetwork make_network(int obs_size, int actions, int hidden, InputEncoding input, QHead head,
                      std::optional<uint64_t> seed) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (seed) torch::manual_seed(*seed);
  return QNetwork(obs_size, actions, hidden, input, head);
}

}  // namespace rodcarry
