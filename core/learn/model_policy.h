#pragma once
// A trained model as an evaluation policy: greedy on its networks, one batched
// forward pass per network per step, max-Q reported on the paper's reward scale.
// An ensemble model (several members) acts on its members' mean Q.
#include <string>

#include "core/learn/model_file.h"
#include "core/sim/evaluator.h"

namespace rodcarry {

class ModelPolicy : public Policy {
 public:
  ModelPolicy(LoadedModel model, const TaskConfig& task);
  std::string name() const override { return name_of(model_.meta.algorithm); }
  int controllers() const override { return layout_.controllers(); }
  const LearnerLayout& layout() const { return layout_; }
  bool has_q() const override { return true; }
  void act(const float* obs, int n, Rng* rngs, Decision* out) override;
  std::unique_ptr<Policy> clone() const override;
  const ModelMeta& meta() const { return model_.meta; }
  LoadedModel& model() { return model_; }
  // Q of every action for one env's observation (2 × 18 floats) on the paper's
  // reward scale: 2 × 4 values (robot 1 then robot 2), or 16 for centralized.
  std::vector<float> action_values(const float* obs);
  // The same for n envs at once (one forward pass per network): out gets
  // n × controllers × actions values.
  void action_values(const float* obs, int n, std::vector<float>& out);

 private:
  // Raw Q of `rows` observations (rows × kObsSize floats) under network k of
  // the layout: the mean over the ensemble's members (one member: its output).
  const float* mean_q(int network, const float* rows_obs, int rows);

  LoadedModel model_;
  LearnerLayout layout_;
  TaskConfig task_;
  std::vector<float> in_, sum_, q_rows_;
  torch::Tensor q_;  // the output mean_q points into (one member)
};

}  // namespace rodcarry
