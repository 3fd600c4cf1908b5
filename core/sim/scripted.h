#pragma once
// A hand-written controller that uses only the four discrete actions of each
// robot. It proves the task solvable, and is a source of demonstrations.
//
// Leader / follower: the robot nearer the door (by distance to go) leads and
// pursues a carrot on the line x = 0 that runs south through the doorway,
// first backing north when the assembly starts too low to line up; the
// follower steers at the leader, which makes it trail like a towed trailer and
// lines the rod up with the doorway. Each robot drives forwards or backwards,
// whichever faces its goal (with hysteresis), and steers with heading feedback.
#include <array>

#include "core/sim/config.h"
#include "core/sim/world.h"

namespace rodcarry {

class ScriptedController {
 public:
  explicit ScriptedController(const TaskConfig& task) : task_(task) {}
  // Call at the start of each episode.
  void reset();
  // Both robots' actions for the current state.
  std::array<int, 2> act(const WorldState& s);
  // Its memory within an episode (for an exact checkpoint): leader, lined up, and each robot's
  // direction.
  std::array<int, 4> memory() const {
    return {leader_, lined_up_ ? 1 : 0, reverse_[0], reverse_[1]};
  }
  void set_memory(const std::array<int, 4>& m) {
    leader_ = m[0];
    lined_up_ = m[1] != 0;
    reverse_ = {m[2], m[3]};
  }

 private:
  int steer(int robot, double heading, double desired);

  TaskConfig task_;
  int leader_ = -1;
  bool lined_up_ = false;
  std::array<int, 2> reverse_{{-1, -1}};  // -1 undecided, 0 forward, 1 backward
};

}  // namespace rodcarry
