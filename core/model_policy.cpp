#include "core/model_policy.h"

#include <algorithm>

#include "core/shaping.h"

namespace rodcarry {

ModelPolicy::ModelPolicy(LoadedModel model, const TaskConfig& task) : model_(std::move(model)), task_(task) {}

std::unique_ptr<Policy> ModelPolicy::clone() const {
  // Each thread gets its own copy of the weights (modules are not thread-safe to share).
  LoadedModel copy;
  copy.meta = model_.meta;
  for (const auto& net : model_.nets) {
    QNetwork n(copy.meta.obs_size, copy.meta.actions, copy.meta.hidden);
    torch::NoGradGuard g;
    auto src = net->parameters(), dst = n->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
    n->eval();
    copy.nets.push_back(n);
  }
  return std::make_unique<ModelPolicy>(std::move(copy), task_);
}

std::vector<float> ModelPolicy::action_values(const float* obs) {
  torch::NoGradGuard g;
  const std::string& algo = model_.meta.algorithm;
  const double phi = team_potential(task_, model_.meta.shaping, obs);
  const int rows = algo == "centralized" ? 1 : 2;
  std::vector<float> out;
  for (int r = 0; r < rows; ++r) {
    QNetwork& net = model_.nets[size_t(algo == "heterogeneous" ? r : 0)];
    const torch::Tensor q =
        net->forward(torch::from_blob(const_cast<float*>(obs + size_t(r) * kObsSize), {1, kObsSize})).contiguous();
    const float* qp = q.data_ptr<float>();
    for (int a = 0; a < model_.meta.actions; ++a) out.push_back(float(qp[a] / model_.meta.reward_scale + phi));
  }
  return out;
}

void ModelPolicy::act(const float* obs, int n, Rng*, Decision* out) {
  torch::NoGradGuard g;
  const int A = model_.meta.actions;
  const std::string& algo = model_.meta.algorithm;
  auto forward = [&](QNetwork& net, const std::vector<float>& x, int rows) {
    return net->forward(torch::from_blob(const_cast<float*>(x.data()), {rows, kObsSize})).contiguous();
  };
  for (int r = 0; r < (algo == "homogeneous" ? 1 : 2); ++r) {
    // homogeneous: every robot of every env in one call; heterogeneous:
    // network r on robot r; centralized: robot 1's view (only r = 0 used).
    if (algo == "centralized" && r == 1) break;
    in_.clear();
    for (int e = 0; e < n; ++e)
      for (int c = 0; c < 2; ++c) {
        if (algo != "homogeneous" && c != r) continue;
        const float* o = obs + (size_t(e) * 2 + c) * kObsSize;
        in_.insert(in_.end(), o, o + kObsSize);
      }
    const int rows = int(in_.size() / kObsSize);
    const torch::Tensor q = forward(model_.nets[size_t(algo == "heterogeneous" ? r : 0)], in_, rows);
    const float* qp = q.data_ptr<float>();
    int k = 0;
    for (int e = 0; e < n; ++e) {
      const double phi = team_potential(task_, model_.meta.shaping, obs + size_t(e) * 2 * kObsSize);
      for (int c = 0; c < 2; ++c) {
        if (algo != "homogeneous" && c != r) continue;
        const float* row = qp + size_t(k++) * A;
        const int best = int(std::max_element(row, row + A) - row);
        const double value = row[best] / model_.meta.reward_scale + phi;
        if (algo == "centralized") {
          out[e].actions = {best / kActions, best % kActions};
          out[e].max_q = {float(value), float(value)};
        } else {
          out[e].actions[size_t(c)] = best;
          out[e].max_q[size_t(c)] = float(value);
        }
      }
    }
  }
}

}  // namespace rodcarry
