#include "core/sim/bench.h"

#include <box2d/box2d.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "core/sim/env.h"
#include "core/sim/rng.h"
#include "core/sim/starts.h"
#include "core/sim/world.h"

namespace rodcarry {

namespace {
using Clock = std::chrono::steady_clock;

// Random-action env steps with resets, for about `seconds`; returns steps/s.
bool stopping(const std::atomic<bool>* stop) { return stop && stop->load(); }

double time_env(const TaskConfig& task, Rng& rng, double seconds, const std::atomic<bool>* stop) {
  Env env(task, /*record_trajectory=*/false);
  env.reset(rng.next());
  long steps = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds && !stopping(stop)) {
    for (int k = 0; k < 500; ++k) {
      StepResult r = env.step({rng.below(kActions), rng.below(kActions)});
      ++steps;
      if (r.terminated || r.truncated) env.reset(rng.next());
    }
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return steps / elapsed;
}

// The bare Box2D step of the same world (walls, robots, rod, joints), with the
// bodies moving so contacts and joints do real work; rebuilding is not timed.
double time_raw(const TaskConfig& task, Rng& rng, double seconds, const std::atomic<bool>* stop) {
  const float dt = float(task.control_period / task.substeps);
  long steps = 0;
  double elapsed = 0;
  while (elapsed < seconds && !stopping(stop)) {
    World world(task, draw_start(task, StartDistribution::Paper, rng));
    b2World& w = world.box2d();
    for (b2Body* b = w.GetBodyList(); b; b = b->GetNext())
      if (b->GetType() == b2_dynamicBody)
        b->SetLinearVelocity(b2Vec2(float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-1.5, 1.5))));
    const auto t0 = Clock::now();
    for (int k = 0; k < 200; ++k) w.Step(dt, task.velocity_iterations, task.position_iterations);
    elapsed += std::chrono::duration<double>(Clock::now() - t0).count();
    steps += 200;
  }
  return elapsed > 0 ? steps / elapsed : 0.0;
}
}  // namespace

EnvBench bench_env(const TaskConfig& task, double seconds, const std::atomic<bool>* stop) {
  EnvBench b;
  b.substeps_per_env_step = task.substeps;
  Rng rng(12345);
  // Interleave rounds and keep each side's best, so a burst of load from
  // another process hits both measurements alike.
  const int rounds = 3;
  for (int r = 0; r < rounds && !stopping(stop); ++r) {
    b.env_steps_per_s =
        std::max(b.env_steps_per_s, time_env(task, rng, seconds / (2 * rounds), stop));
    b.raw_physics_steps_per_s =
        std::max(b.raw_physics_steps_per_s, time_raw(task, rng, seconds / (2 * rounds), stop));
  }
  b.stopped = stopping(stop);
  return b;
}

std::string bench_env_json(const EnvBench& b) {
  nlohmann::ordered_json j;
  j["env_steps_per_s"] = b.env_steps_per_s;
  j["raw_physics_steps_per_s"] = b.raw_physics_steps_per_s;
  j["substeps_per_env_step"] = b.substeps_per_env_step;
  j["env_step_over_raw_substeps"] = b.overhead_ratio();
  return j.dump();
}

}  // namespace rodcarry
