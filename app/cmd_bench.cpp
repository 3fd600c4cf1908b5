// `rodcarry bench env|learner`: throughput figures measured in one run.
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include <nlohmann/json.hpp>

#include <chrono>

#include "core/bench.h"
#include "core/trainer.h"

namespace rodcarry {
namespace {

class BenchCommand : public Command {
 public:
  explicit BenchCommand(CLI::App& app)
      : Command(app.add_subcommand("bench", "measure simulation and learning throughput")) {
    sub_->add_option("what", what_, "env | learner")->required()->check(CLI::IsMember({"env", "learner"}));
    sub_->add_option("--algo", algo_, "learner to measure (bench learner)")
        ->check(CLI::IsMember({"homogeneous", "heterogeneous", "centralized"}));
    sub_->add_option("--seconds", seconds_, "measuring time")->check(CLI::Range(0.1, 600.0));
    sub_->add_flag("--json", json_, "print one JSON object");
    flags_.add_to(sub_);
  }

  int run() override {
    Config config = flags_.resolve();
    if (what_ == "learner") return learner(config);
    const EnvBench b = bench_env(config.task, seconds_);
    if (json_) {
      std::cout << bench_env_json(b) << "\n";
    } else {
      std::printf("env steps/s (one thread):      %.0f\n", b.env_steps_per_s);
      std::printf("bare Box2D steps/s, same world: %.0f\n", b.raw_physics_steps_per_s);
      std::printf("sub-steps per env step:         %d\n", b.substeps_per_env_step);
      std::printf("env step / its bare sub-steps:  %.2f (target <= 2)\n", b.overhead_ratio());
    }
    return 0;
  }

 private:
  // A real training loop (default profile), timed after its memory holds
  // train.learning_starts transitions so that every step includes learning.
  int learner(Config config) {
    config.train.algo = algo_;
    config.train.steps = int64_t(1) << 40;
    Trainer trainer(config, 1);
    while (trainer.memories()[0]->size() < std::max<int64_t>(config.train.learning_starts, config.train.batch))
      trainer.step();
    const LoopTimes before = trainer.times();
    const int64_t steps0 = trainer.interactions();
    const auto t0 = std::chrono::steady_clock::now();
    double elapsed = 0;
    while (elapsed < seconds_) {
      trainer.step();
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const LoopTimes& t = trainer.times();
    const double total = t.total - before.total;
    const double network = (t.act_forward - before.act_forward) + (t.update - before.update);
    nlohmann::ordered_json j;
    j["algo"] = algo_;
    j["updates_per_s"] = double(t.updates - before.updates) / elapsed;
    j["batch"] = config.train.batch;
    j["env_steps_per_s_training"] = double(trainer.interactions() - steps0) / elapsed;
    j["share_outside_network"] = 1.0 - network / total;
    j["torch_threads"] = config.train.torch_threads;
    if (json_) {
      std::cout << j.dump() << "\n";
    } else {
      std::printf("%s training loop, batch %d, %d torch thread(s):\n", algo_.c_str(), config.train.batch,
                  config.train.torch_threads);
      std::printf("  env steps/s with learning:  %.0f (the original: about 12)\n", j["env_steps_per_s_training"].get<double>());
      std::printf("  gradient updates/s:         %.1f\n", j["updates_per_s"].get<double>());
      std::printf("  time outside forward/backward (simulation, memory, glue): %.1f %%\n",
                  100 * j["share_outside_network"].get<double>());
    }
    return 0;
  }

  std::string algo_ = "homogeneous";
  std::string what_;
  double seconds_ = 3.0;
  bool json_ = false;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_bench(CLI::App& app) { return std::make_unique<BenchCommand>(app); }

}  // namespace rodcarry
