#pragma once
// Cross-play (docs/design.md, "Partners"): the two robots driven by two
// different controllers. Each robot's controller is what drives that robot in
// a policy: a decentralized model's network for that robot (a homogeneous
// model's one shared network, a heterogeneous model's network of that robot)
// fed that robot's observation; a centralized model's joint network fed the
// joint state, of whose joint action the robot takes its own half (the half
// it chose for the other robot is dropped); the scripted controller's choice
// for that robot; or a uniformly random action.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/sim/evaluator.h"
#include "core/sim/scripted.h"

namespace rodcarry {

// The scripted controller (core/sim/scripted.h) as a policy: its world state
// is read from robot 1's observation (self, rod, teammate: every pose), one
// controller's memory per slot of the caller's batch.
class ScriptedPolicy : public Policy {
 public:
  explicit ScriptedPolicy(const TaskConfig& task) : task_(task) {}
  std::string name() const override { return "scripted"; }
  int controllers() const override { return 2; }
  bool has_q() const override { return false; }
  void act(const float* obs, int n, Rng* rngs, Decision* out) override;
  std::unique_ptr<Policy> clone() const override { return std::make_unique<ScriptedPolicy>(task_); }
  void begin(int slot) override;
  void at(const int* slots, int n) override { slots_.assign(slots, slots + n); }

 private:
  ScriptedController& controller(int slot);
  TaskConfig task_;
  std::vector<ScriptedController> controllers_;  // by slot
  std::vector<int> slots_;                       // of the next act's envs (none: 0, 1, ...)
};

// Robot 1 driven by `first`'s robot-1 controller, robot 2 by `second`'s
// robot-2 controller (either may be any policy). epsilon[r]: the probability
// that robot r acts uniformly at random instead at a step, drawn from that
// env's random stream. Both policies see every observation and are called on
// the whole batch, exactly as they are alone: a pair of two copies of one
// model drives both robots as that model does, step for step.
class PairPolicy : public Policy {
 public:
  PairPolicy(std::unique_ptr<Policy> first, std::unique_ptr<Policy> second,
             std::array<double, 2> epsilon = {0, 0});
  // "homogeneous × scripted"
  std::string name() const override;
  int controllers() const override { return 2; }
  // Q-values (and ΔQ) when both robots' controllers are networks of
  // decentralized models: each robot's is its own network's max Q.
  bool has_q() const override;
  void act(const float* obs, int n, Rng* rngs, Decision* out) override;
  std::unique_ptr<Policy> clone() const override;
  void begin(int slot) override;
  void at(const int* slots, int n) override;
  const Policy& first() const { return *first_; }
  const Policy& second() const { return *second_; }
  const std::array<double, 2>& epsilon() const { return epsilon_; }

 private:
  std::unique_ptr<Policy> first_, second_;
  std::array<double, 2> epsilon_;
  std::vector<Decision> a_, b_;
};

}  // namespace rodcarry
