// `rodcarry eval`: success rate, outcomes, mean steps and ΔQ over seeded trials.
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "core/error.h"
#include "core/evaluator.h"
#include "core/presets.h"

namespace rodcarry {
namespace {

class EvalCommand : public Command {
 public:
  explicit EvalCommand(CLI::App& app)
      : Command(app.add_subcommand("eval", "evaluate a policy over seeded random starts or presets")) {
    auto* policy = sub_->add_option("--policy", policy_, "built-in policy: random")
                       ->check(CLI::IsMember({"random"}));
    auto* model = sub_->add_option("--model", model_, "a run directory (its final model) or a model directory");
    policy->excludes(model);
    trials_opt_ = sub_->add_option("--trials", trials_, "number of trials (default 1000; 1 with --pose)")
                      ->check(CLI::Range(1, 10000000));
    sub_->add_option("--seed", seed_, "seed of the trials' starts and random streams")
        ->check(CLI::NonNegativeNumber);
    sub_->add_option("--starts", starts_, "start distribution of the random trials: paper (default) | any | tight");
    sub_->add_option("--state-noise", noise_, "σ of Gaussian noise on every controller input")
        ->check(CLI::Range(0.0, 10.0));
    sub_->add_option("--action-random", action_random_,
                     "probability that a controller takes a uniformly random action")
        ->check(CLI::Range(0.0, 1.0));
    auto* presets = sub_->add_option("--presets", presets_, "run every start of a presets file");
    auto* pose = sub_->add_option("--pose", pose_, "start x,y,phi[,th1,th2] (rod centre, rod angle, headings)");
    presets->excludes(pose);
    sub_->add_flag("--json", json_, "print one JSON object");
    flags_.add_to(sub_);
  }

  int run() override {
    const Config config = flags_.resolve();
    EvalOptions opt;
    opt.seed = seed_;
    opt.state_noise = noise_;
    opt.action_random = action_random_;
    opt.trials = trials_;
    opt.distribution = parse_start_distribution(starts_);
    std::vector<std::string> names;
    if (!presets_.empty()) {
      for (const auto& p : load_presets(presets_, config.task)) {
        opt.starts.push_back(p.start);
        names.push_back(p.name);
      }
      if (trials_opt_->count() == 0) opt.trials = int(opt.starts.size());
    } else if (!pose_.empty()) {
      opt.starts.push_back(checked_pose(pose_, config.task));
      names.push_back("pose " + pose_);
      if (trials_opt_->count() == 0) opt.trials = 1;
    }
    const std::unique_ptr<Policy> policy = make_policy(model_, policy_, config.task);
    const EvalResult r = evaluate(config.task, *policy, opt);
    if (json_) {
      std::cout << eval_json(r, names) << "\n";
      return 0;
    }
    std::printf("%s policy, %d trials (seed %llu): success rate %.3f (success %d, wall %d, timeout %d)\n",
                policy->name().c_str(), r.trials, (unsigned long long)r.seed, r.success_rate, r.success,
                r.wall, r.timeout);
    if (r.mean_steps_success) std::printf("mean steps to success: %.1f\n", *r.mean_steps_success);
    if (r.delta_q_mean) std::printf("delta Q: %.2f ± %.2f\n", *r.delta_q_mean, *r.delta_q_std);
    if (!names.empty())
      for (size_t i = 0; i < r.per_trial.size(); ++i) {
        const auto& t = r.per_trial[i];
        std::printf("  %-40s %-8s %4d steps  %6.2f m\n", names[i % names.size()].c_str(),
                    outcome_name(t.outcome), t.steps, t.distance);
      }
    std::printf("%.2f s\n", r.seconds);
    return 0;
  }

 private:
  std::string policy_, model_, presets_, pose_, starts_ = "paper";
  int trials_ = 1000;
  unsigned long long seed_ = 1;
  double noise_ = 0, action_random_ = 0;
  bool json_ = false;
  CLI::Option* trials_opt_ = nullptr;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_eval(CLI::App& app) { return std::make_unique<EvalCommand>(app); }

}  // namespace rodcarry
