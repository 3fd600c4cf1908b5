#pragma once
// The learner layout (docs/design.md §4): for each algorithm, which network
// sees which robot, how a controller's action becomes the two robots'
// actions, how Q-values become each robot's greedy decision, and whether ΔQ
// is defined. Made once from the algorithm; the trainer, the model policy,
// the value map, the app's session and its Q panel all read it here.
//
//   homogeneous    2 controllers, 1 network shared by both robots, 4 actions
//   heterogeneous  2 controllers, 1 network per robot,             4 actions
//   centralized    1 controller,  1 network over the joint action, 16 actions
#include <array>

#include "core/sim/config.h"
#include "core/sim/drive.h"

namespace rodcarry {

// A greedy decision: each robot's action and max-Q (a joint decision's value
// is both robots'), and the controllers' own action indices.
// The joint action index of the robots' actions (centralized: 4·a1 + a2), and back.
inline int joint_action(std::array<int, 2> a) { return a[0] * kActions + a[1]; }
inline std::array<int, 2> split_joint(int joint) { return {joint / kActions, joint % kActions}; }

struct GreedyDecision {
  std::array<int, 2> robot_actions{};
  std::array<float, 2> max_q{};
  std::array<int, 2> chosen{};  // per controller (the joint index for centralized)
};

// The greedy decision from `controllers` × `actions` Q-values (one
// controller: a joint action over both robots); the first best action wins a
// tie. For a record that keeps only its counts (the app's episode records).
GreedyDecision greedy_decision(const float* q, int controllers, int actions);

class LearnerLayout {
 public:
  explicit LearnerLayout(Algo algo)
      : algo_(algo),
        controllers_(algo == Algo::Centralized ? 1 : 2),
        networks_(algo == Algo::Heterogeneous ? 2 : 1),
        actions_(algo == Algo::Centralized ? kJointActions : kActions) {}

  Algo algo() const { return algo_; }
  // Deciders per step: one per robot, or one for both.
  int controllers() const { return controllers_; }
  // Networks one training learns: one per robot (heterogeneous) or one.
  int networks() const { return networks_; }
  // Outputs of a controller's network: the robot's 4 actions, or 16 joint ones.
  int actions() const { return actions_; }
  // Which network of a training controller c uses.
  int network_of(int controller) const { return networks_ == 2 ? controller : 0; }
  // Each robot has its own Q (ΔQ, the paper's cooperation metric, is defined).
  bool has_delta_q() const { return controllers_ == 2; }
  // The robot whose observation controller c reads (centralized: robot 1's,
  // which holds the whole state).
  int observed_robot(int controller) const { return controller; }

  // The robots' actions for the controllers' choices (`chosen` holds
  // controllers() values).
  std::array<int, 2> robot_actions(const int* chosen) const {
    if (controllers_ == 1) return split_joint(chosen[0]);
    return {chosen[0], chosen[1]};
  }
  // The controllers' choices that give the robots' `actions` (the inverse).
  std::array<int, 2> chosen_for(std::array<int, 2> actions) const {
    if (controllers_ == 1) return {joint_action(actions), 0};
    return actions;
  }
  // The greedy decision from controllers() × actions() Q-values.
  GreedyDecision greedy(const float* q) const;

 private:
  Algo algo_;
  int controllers_, networks_, actions_;
};

inline GreedyDecision greedy_decision(const float* q, int controllers, int actions) {
  GreedyDecision d;
  for (int c = 0; c < controllers; ++c) {
    const float* row = q + c * actions;
    int best = 0;
    for (int a = 1; a < actions; ++a)
      if (row[a] > row[best]) best = a;
    d.chosen[size_t(c)] = best;
    d.max_q[size_t(c)] = row[best];
  }
  if (controllers == 1) {
    d.max_q[1] = d.max_q[0];
    d.robot_actions = split_joint(d.chosen[0]);
  } else {
    d.robot_actions = {d.chosen[0], d.chosen[1]};
  }
  return d;
}

inline GreedyDecision LearnerLayout::greedy(const float* q) const {
  return greedy_decision(q, controllers_, actions_);
}

// The layout's counts by algorithm, where no layout object is at hand.
inline int controllers(Algo a) { return LearnerLayout(a).controllers(); }
inline int network_count(Algo a) { return LearnerLayout(a).networks(); }

}  // namespace rodcarry
