// `rodcarry eval`: success rate, outcomes, mean steps and ΔQ over seeded trials.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include "app/commands.h"
#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/sim/error.h"
#include "core/sim/evaluator.h"
#include "core/sim/files.h"
#include "core/sim/presets.h"
#include "core/sim/stats.h"

namespace rodcarry {
namespace {

class EvalCommand : public Command {
 public:
  explicit EvalCommand(CLI::App& app)
      : Command(
            app.add_subcommand("eval", "evaluate a policy over seeded random starts or presets")) {
    auto* policy =
        sub_->add_option("--policy", policy_,
                         "built-in policy: random, or scripted (the hand-written controller)")
            ->check(CLI::IsMember({"random", "scripted"}));
    auto* model =
        sub_->add_option(
                "--model", models_,
                "a run directory (its final model) or a model directory; given more than once, "
                "the ensemble of those models (their mean Q decides)")
            ->check(non_empty());
    policy->excludes(model);
    trials_opt_ =
        sub_->add_option("--trials", trials_, "number of trials (default 1000; 1 with --pose)")
            ->check(integer_in(1, 10000000));
    sub_->add_option("--seed", seed_, "seed of the trials' starts and random streams")
        ->check(seed_value());
    run_flags_.add_to(sub_);
    auto* presets = sub_->add_option("--presets", presets_, "run every start of a presets file")
                        ->check(non_empty());
    auto* pose = sub_->add_option("--pose", pose_,
                                  "start x,y,phi[,th1,th2] (rod centre in m, rod angle, headings; "
                                  "angles in rad, or in degrees as 90deg)")
                     ->check(non_empty());
    presets->excludes(pose);
    sub_->add_option(
            "--failures", failures_,
            "write the starts of the trials that did not succeed to this presets file (.toml), "
            "to replay with --presets or open in gui --presets")
        ->check(non_empty());
    sub_->add_flag("--json", json_, "print one JSON object");
    partner_.add_to(sub_);
    flags_.add_to(sub_);
  }

  int run() override {
    const Config config = flags_.resolve();
    if (!failures_.empty()) {
      std::error_code ec;
      if (!presets_.empty() && std::filesystem::equivalent(presets_, failures_, ec))
        throw InputError("--failures " + failures_ +
                         ": that is the --presets file being run (accepted: another path)");
      check_output_file("--failures", failures_, ".toml");
    }
    EvalOptions opt;
    opt.seed = seed_;
    opt.trials = trials_;
    run_flags_.apply(opt);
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
    // --partner, --partner-robot or --partner-epsilon given: the JSON names both controllers.
    const bool partnered = sub_->count("--partner") + sub_->count("--partner-robot") +
                               sub_->count("--partner-epsilon") >
                           0;
    std::unique_ptr<Policy> policy = make_policy(models_, policy_, config.task);
    const auto* model_policy = dynamic_cast<const ModelPolicy*>(policy.get());
    const int members = model_policy ? model_policy->meta().members : 0;
    policy = with_partner(std::move(policy), partner_, config.task);
    opt.stop = &stop_requested();
    // Each trial's result is kept only when it is shown or written: a
    // million random starts are streamed into the totals.
    opt.keep_per_trial = !names.empty();
    // Failures are kept up to what a presets file can hold (an entry is
    // more than 64 bytes), not one result per trial.
    if (!failures_.empty()) opt.keep_failures = int(kMaxPresetsBytes / 64);
    const EvalResult r = evaluate(config.task, *policy, opt);
    if (r.stopped) {
      std::fprintf(stderr, "rodcarry: eval interrupted before its trials ended; no result\n");
      return 130;
    }
    EvalSetup setup;
    setup.names = names;
    setup.random_starts = presets_.empty() && pose_.empty();
    setup.policy = policy_;
    setup.random_policy = policy_ == "random";
    setup.members = members;
    for (const std::string& m : models_) setup.models.push_back(resolve_model_dir(m));
    setup.starts = setup.random_starts ? name_of(opt.distribution)
                   : presets_.empty()  ? "pose"
                                       : "presets";
    setup.state_noise = opt.state_noise;
    setup.action_random = opt.action_random;
    // Who drove each robot: the model's controller, and the partner's.
    if (partnered) {
      std::string model_name;
      for (const std::string& m : setup.models) model_name += (model_name.empty() ? "" : " + ") + m;
      if (models_.empty()) model_name = policy_;
      const std::string partner_name =
          partner_.partner == "same" ? model_name : controller_name(partner_.partner);
      setup.partnered = true;
      setup.robot1 = partner_.robot == 1 ? partner_name : model_name;
      setup.robot2 = partner_.robot == 2 ? partner_name : model_name;
      setup.partner_controller = partner_.partner == "same" ? "same" : partner_name;
      setup.partner_robot = partner_.robot;
      setup.partner_epsilon = partner_.epsilon;
      setup.random_partner = partner_.partner == "random";
    }
    const bool random_starts = setup.random_starts;
    const bool drawn = setup.drawn();
    const Interval iv = wilson_interval(r.success, r.trials);
    std::vector<Preset> failed;
    size_t written = 0;
    if (!failures_.empty()) {
      failed = failed_trials(
          r, names,
          std::string(name_of(opt.distribution)) + " starts, seed " + std::to_string(seed_) + ",");
      written = save_presets(failures_, failed);
      const size_t all_failed = size_t(r.wall) + size_t(r.timeout);
      if (written < all_failed)
        std::fprintf(stderr,
                     "rodcarry: note: %s holds the first %zu of the %zu failed starts: a presets "
                     "file holds at most %d MiB (what --presets reads)\n",
                     failures_.c_str(), written, all_failed, int(kMaxPresetsBytes >> 20));
      setup.has_failures = true;
      setup.failures_file = failures_;
      setup.failures_count = all_failed;
      setup.failures_written = written;
    }
    if (json_) {
      std::cout << eval_report_json(r, setup) << "\n";
      return 0;
    }
    const std::string label = policy_label(*policy);
    if (partnered) {
      char noisy[64] = "";
      if (partner_.epsilon > 0)
        std::snprintf(noisy, sizeof noisy, " (a random action with probability %.2f)",
                      partner_.epsilon);
      std::printf("robot 1: %s%s; robot 2: %s%s\n", setup.robot1.c_str(),
                  partner_.robot == 1 ? noisy : "", setup.robot2.c_str(),
                  partner_.robot == 2 ? noisy : "");
    }
    char interval[48] = "";
    if (drawn) std::snprintf(interval, sizeof interval, "; 95 %% interval %.3f–%.3f", iv.lo, iv.hi);
    // The seed draws the starts, the noise, the random actions and a random
    // policy's actions (`drawn`); a greedy model on given starts, noiseless, needs none.
    char drawn_from[96];
    if (random_starts)
      std::snprintf(drawn_from, sizeof drawn_from, "seed %llu, %s starts",
                    (unsigned long long)r.seed, name_of(opt.distribution));
    else if (drawn)
      std::snprintf(drawn_from, sizeof drawn_from, "given starts, seed %llu",
                    (unsigned long long)r.seed);
    else
      std::snprintf(drawn_from, sizeof drawn_from, "given starts");
    std::printf(
        "%s policy, %d trial%s (%s): success rate %.3f (success %d, wall %d, timeout %d%s)\n",
        label.c_str(), r.trials, r.trials == 1 ? "" : "s", drawn_from, r.success_rate, r.success,
        r.wall, r.timeout, interval);
    if (r.mean_steps_success) std::printf("mean steps to success: %.1f\n", *r.mean_steps_success);
    if (r.delta_q_mean) std::printf("delta Q: %.2f ± %.2f\n", *r.delta_q_mean, *r.delta_q_std);
    if (!names.empty())
      for (size_t i = 0; i < r.per_trial.size(); ++i) {
        const auto& t = r.per_trial[i];
        std::printf("  %-40s %-8s %4d steps  %6.2f m\n",
                    printable_name(names[i % names.size()]).c_str(), outcome_name(t.outcome),
                    t.steps, t.distance);
      }
    if (!failures_.empty() && failed.empty())
      std::printf("no trial failed: %s holds no starts\n", failures_.c_str());
    else if (!failures_.empty())
      std::printf("wrote %zu failed start%s to %s (replay: eval --presets %s%s)\n", written,
                  written == 1 ? "" : "s", failures_.c_str(), failures_.c_str(),
                  policy_ != "random" && opt.state_noise == 0 && opt.action_random == 0 &&
                          partner_.partner != "random" && partner_.epsilon == 0
                      ? ""
                      : "; with noise or a random policy a replay draws new random numbers, so its "
                        "outcomes differ");
    std::printf("%.2f s\n", r.seconds);
    return 0;
  }

 private:
  std::string policy_, presets_, pose_, failures_;
  std::vector<std::string> models_;
  int trials_ = 1000;
  unsigned long long seed_ = 1;
  bool json_ = false;
  CLI::Option* trials_opt_ = nullptr;
  RunFlags run_flags_;
  PartnerSpec partner_;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_eval(CLI::App& app) { return std::make_unique<EvalCommand>(app); }

}  // namespace rodcarry
