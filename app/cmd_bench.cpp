// `rodcarry bench env|learner`: throughput figures measured in one run.
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "core/bench.h"

namespace rodcarry {
namespace {

class BenchCommand : public Command {
 public:
  explicit BenchCommand(CLI::App& app)
      : Command(app.add_subcommand("bench", "measure simulation and learning throughput")) {
    sub_->add_option("what", what_, "env")->required()->check(CLI::IsMember({"env"}));
    sub_->add_option("--seconds", seconds_, "measuring time")->check(CLI::Range(0.1, 600.0));
    sub_->add_flag("--json", json_, "print one JSON object");
    flags_.add_to(sub_);
  }

  int run() override {
    const Config config = flags_.resolve();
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
  std::string what_;
  double seconds_ = 3.0;
  bool json_ = false;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_bench(CLI::App& app) { return std::make_unique<BenchCommand>(app); }

}  // namespace rodcarry
