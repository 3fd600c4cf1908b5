// Google Benchmark for the hot paths (not part of the test suite):
//   build/tests/rodcarry_benchmarks
// Compare ratios within one run; the machine is shared and noisy.
#include <benchmark/benchmark.h>
#include <box2d/box2d.h>

#include "core/learn/dqn.h"
#include "core/sim/env.h"
#include "core/sim/starts.h"
#include "core/sim/vec_env.h"
#include "core/sim/world.h"

using namespace rodcarry;

static void BM_EnvStep(benchmark::State& state) {
  TaskConfig t;
  Env env(t, false);
  Rng rng(1);
  env.reset(rng.next());
  for (auto _ : state) {
    StepResult r = env.step({rng.below(4), rng.below(4)});
    if (r.terminated || r.truncated) env.reset(rng.next());
  }
}
BENCHMARK(BM_EnvStep);

// The bare Box2D sub-steps of one env step (same world), for the ratio.
static void BM_RawSubsteps(benchmark::State& state) {
  TaskConfig t;
  Rng rng(2);
  World w(t, draw_start(t, StartDistribution::Paper, rng));
  const float dt = float(t.control_period / t.substeps);
  for (auto _ : state)
    for (int k = 0; k < t.substeps; ++k)
      w.box2d().Step(dt, t.velocity_iterations, t.position_iterations);
}
BENCHMARK(BM_RawSubsteps);

static void BM_VecEnvStep16(benchmark::State& state) {
  TaskConfig t;
  VecEnv v(t, 16, 3);
  std::vector<int> a(32, 0);
  Rng rng(3);
  for (auto _ : state) {
    for (auto& x : a) x = rng.below(4);
    v.step(a);
  }
  state.SetItemsProcessed(state.iterations() * 16);
}
BENCHMARK(BM_VecEnvStep16);

static void BM_QForward32(benchmark::State& state) {
  torch::set_num_threads(1);
  DoubleDqn d(DqnConfig{}, 1);
  std::vector<float> x(32 * 18, 0.1f), q(32 * 4);
  for (auto _ : state) d.q_values(x.data(), 32, q.data());
}
BENCHMARK(BM_QForward32);

static void BM_Update(benchmark::State& state) {
  torch::set_num_threads(1);
  DoubleDqn d(DqnConfig{}, 1);
  ReplayBuffer rb(10000, 18);
  Rng rng(4);
  std::vector<float> o(18);
  for (int i = 0; i < 10000; ++i) {
    for (auto& v : o) v = float(rng.uniform(-1, 1));
    rb.push(o.data(), rng.below(4), -0.001f, o.data(), 0.97f);
  }
  TransitionBatch b;
  for (auto _ : state) {
    rb.sample(int(state.range(0)), rng, b);
    d.update(b);
  }
}
BENCHMARK(BM_Update)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
