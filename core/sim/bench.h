#pragma once
// `rodcarry bench env`: env steps per second on one thread and, in the same
// run and interleaved with it, the bare Box2D step rate of the same world, so
// the ratio is fair on a noisy shared machine.
#include <atomic>
#include <string>

#include "core/sim/config.h"

namespace rodcarry {

struct EnvBench {
  double env_steps_per_s = 0;
  double raw_physics_steps_per_s = 0;
  int substeps_per_env_step = 0;
  bool stopped = false;
  // Cost of one env step over the cost of its bare sub-steps (target ≤ 2).
  double overhead_ratio() const {
    return raw_physics_steps_per_s / (env_steps_per_s * substeps_per_env_step);
  }
};

// With `stop` set (a Ctrl-C), it returns within a fraction of a second with
// `stopped`: its figures are then not valid.
EnvBench bench_env(const TaskConfig& task, double seconds = 3.0,
                   const std::atomic<bool>* stop = nullptr);
std::string bench_env_json(const EnvBench& b);

}  // namespace rodcarry
