#include "core/learn/model_policy.h"

#include <algorithm>

#include "core/sim/shaping.h"

namespace rodcarry {

ModelPolicy::ModelPolicy(LoadedModel model, const TaskConfig& task)
    : model_(std::move(model)), layout_(model_.meta.algorithm), task_(task) {}

std::unique_ptr<Policy> ModelPolicy::clone() const {
  // Each thread gets its own copy of the weights (modules are not thread-safe to share).
  return std::make_unique<ModelPolicy>(copy_model(model_), task_);
}

const float* ModelPolicy::mean_q(int network, const float* rows_obs, int rows) {
  const int A = model_.meta.actions, M = model_.meta.members;
  for (int m = 0; m < M; ++m) {
    q_ = model_.nets[size_t(m * layout_.networks() + network)]
             ->forward(torch::from_blob(const_cast<float*>(rows_obs), {rows, kObsSize}))
             .contiguous();
    if (M == 1) return q_.data_ptr<float>();
    const float* qp = q_.data_ptr<float>();
    if (m == 0)
      sum_.assign(qp, qp + size_t(rows) * A);
    else
      for (size_t i = 0; i < sum_.size(); ++i) sum_[i] += qp[i];
  }
  for (float& v : sum_) v /= float(M);
  return sum_.data();
}

std::vector<float> ModelPolicy::action_values(const float* obs) {
  torch::NoGradGuard g;
  const double phi = team_potential(task_, model_.meta.shaping, obs);
  std::vector<float> out;
  for (int r = 0; r < controllers(); ++r) {
    const float* qp =
        mean_q(layout_.network_of(r), obs + size_t(layout_.observed_robot(r)) * kObsSize, 1);
    for (int a = 0; a < model_.meta.actions; ++a)
      out.push_back(float(paper_scale_q(qp[a], model_.meta.reward_scale, phi)));
  }
  return out;
}

void ModelPolicy::action_values(const float* obs, int n, std::vector<float>& out) {
  torch::NoGradGuard g;
  const int A = model_.meta.actions, C = controllers();
  out.assign(size_t(n) * C * A, 0.f);
  for (int c = 0; c < C; ++c) {
    in_.resize(size_t(n) * kObsSize);
    for (int e = 0; e < n; ++e)
      std::copy_n(obs + (size_t(e) * 2 + layout_.observed_robot(c)) * kObsSize, kObsSize,
                  in_.begin() + size_t(e) * kObsSize);
    const float* qp = mean_q(layout_.network_of(c), in_.data(), n);
    for (int e = 0; e < n; ++e) {
      const double phi = team_potential(task_, model_.meta.shaping, obs + size_t(e) * 2 * kObsSize);
      for (int a = 0; a < A; ++a)
        out[(size_t(e) * C + c) * A + a] =
            float(paper_scale_q(qp[size_t(e) * A + a], model_.meta.reward_scale, phi));
    }
  }
}

void ModelPolicy::act(const float* obs, int n, Rng*, Decision* out) {
  torch::NoGradGuard g;
  const int A = layout_.actions(), C = layout_.controllers();
  // One forward pass per network over the rows of every controller that
  // uses it (homogeneous: both robots of every env in one call).
  q_rows_.resize(size_t(n) * C * A);
  for (int k = 0; k < layout_.networks(); ++k) {
    in_.clear();
    for (int e = 0; e < n; ++e)
      for (int c = 0; c < C; ++c) {
        if (layout_.network_of(c) != k) continue;
        const float* o = obs + (size_t(e) * 2 + layout_.observed_robot(c)) * kObsSize;
        in_.insert(in_.end(), o, o + kObsSize);
      }
    const float* qp = mean_q(k, in_.data(), int(in_.size() / kObsSize));
    int row = 0;
    for (int e = 0; e < n; ++e)
      for (int c = 0; c < C; ++c)
        if (layout_.network_of(c) == k)
          std::copy_n(qp + size_t(row++) * A, A, q_rows_.begin() + (size_t(e) * C + c) * A);
  }
  for (int e = 0; e < n; ++e) {
    const double phi = team_potential(task_, model_.meta.shaping, obs + size_t(e) * 2 * kObsSize);
    const GreedyDecision d = layout_.greedy(q_rows_.data() + size_t(e) * C * A);
    out[e].actions = d.robot_actions;
    for (int r = 0; r < 2; ++r)
      out[e].max_q[size_t(r)] =
          float(paper_scale_q(d.max_q[size_t(r)], model_.meta.reward_scale, phi));
  }
}

}  // namespace rodcarry
