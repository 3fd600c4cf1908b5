// `rodcarry render`: runs one episode and writes its trajectory figure as a
// PNG, headless (OSMesa), with no display needed.
#include <cstdio>

#include "app/commands.h"
#include "core/sim/files.h"
#include "core/sim/error.h"
#include "core/sim/evaluator.h"
#include "core/sim/presets.h"
#include "ui/offscreen.h"
#include "ui/trajectory_figure.h"

namespace rodcarry {
namespace {

class RenderCommand : public Command {
 public:
  explicit RenderCommand(CLI::App& app)
      : Command(app.add_subcommand("render", "run one episode and write its trajectory figure (PNG)")) {
    auto* model = sub_->add_option("--model", model_, "a run directory (its final model) or a model directory")
                      ->check(non_empty());
    auto* policy = sub_->add_option("--policy", policy_, "built-in policy: random")->check(CLI::IsMember({"random"}));
    model->excludes(policy);
    auto* kase = sub_->add_option("--case", case_, "the K-th start (1-based) of the shipped presets")->check(integer_in(1, 1000000));
    auto* pose = sub_->add_option("--pose", pose_, "start x,y,phi[,th1,th2]")->check(non_empty());
    kase->excludes(pose);
    auto* all = sub_->add_flag("--all-cases", all_cases_, "every start of the presets file, as a grid");
    all->excludes(kase);
    all->excludes(pose);
    sub_->add_option("--presets", presets_, "presets file for --case (default: the shipped cases)")->check(non_empty());
    sub_->add_option("--out", out_, "PNG file to write")->required()->check(non_empty());
    sub_->add_option("--size", size_, "image size WxH")->check(non_empty());
    sub_->add_option("--seed", seed_, "seed of the random policy and of the perturbations")->check(seed_value());
    run_flags_.add_to(sub_);
    flags_.add_to(sub_);
  }

  int run() override {
    if (case_ == 0 && pose_.empty() && !all_cases_)
      throw InputError("render: give --case K, --all-cases or --pose x,y,phi[,th1,th2]");
    int w = 0, h = 0;
    ui::parse_size(size_.empty() ? (all_cases_ ? "1500x1560" : "1200x1000") : size_, w, h);
    if (out_.size() < 4 || out_.substr(out_.size() - 4) != ".png") throw InputError("--out " + out_ + ": expected a .png file");
    check_writable(out_);
    const Config config = flags_.resolve();
    if (all_cases_) return grid(config, w, h);
    InitialCondition start;
    std::string where;
    if (case_ > 0) {
      const std::string file = presets_.empty() ? asset_path("presets/cases.toml") : presets_;
      const auto presets = load_presets(file, config.task);
      if (case_ > int(presets.size()))
        throw InputError("--case " + std::to_string(case_) + ": " + file + " has cases 1 to " + std::to_string(presets.size()));
      start = presets[size_t(case_ - 1)].start;
      where = "case " + std::to_string(case_) + " (" + presets[size_t(case_ - 1)].name + ")";
    } else {
      start = checked_pose(pose_, config.task);
      where = "pose " + pose_;
    }
    const std::unique_ptr<Policy> policy = make_policy(model_, policy_, config.task);
    EvalOptions opt;
    opt.trials = 1;
    opt.seed = seed_;
    opt.threads = 1;
    opt.starts = {start};
    opt.keep_trajectories = true;
    run_flags_.apply(opt);
    const EvalResult r = evaluate(config.task, *policy, opt);
    const TrialResult& trial = r.per_trial.front();
    const std::string title = policy->name() + " policy, " + where + ": " + ui::trial_summary(trial, policy->has_q() && policy->controllers() == 2);
    ui::OffscreenRenderer renderer(w, h);
    const auto& pixels = renderer.render([&] { ui::draw_trajectory_figure(config.task, trial, title); });
    ui::write_png(out_, w, h, pixels);
    std::printf("%s\nwrote %s (%dx%d)\n", title.c_str(), out_.c_str(), w, h);
    return 0;
  }

 private:
  // Every preset in a grid of three columns, each cell titled with its outcome.
  int grid(const Config& config, int w, int h) {
    const std::string file = presets_.empty() ? asset_path("presets/cases.toml") : presets_;
    const auto presets = load_presets(file, config.task);
    const std::unique_ptr<Policy> policy = make_policy(model_, policy_, config.task);
    EvalOptions opt;
    opt.trials = int(presets.size());
    opt.seed = seed_;
    for (const auto& p : presets) opt.starts.push_back(p.start);
    opt.keep_trajectories = true;
    run_flags_.apply(opt);
    const EvalResult r = evaluate(config.task, *policy, opt);
    std::vector<ui::GridCell> cells;
    const bool q = policy->has_q() && policy->controllers() == 2;
    for (size_t i = 0; i < presets.size(); ++i)
      cells.push_back({&r.per_trial[i], std::to_string(i + 1) + ". " + presets[i].name + "\n" + ui::trial_summary(r.per_trial[i], q)});
    const std::string title = policy->name() + " policy on the " + std::to_string(presets.size()) + " cases of " + file +
                              ": " + std::to_string(r.success) + " successes";
    ui::OffscreenRenderer renderer(w, h);
    ui::write_png(out_, w, h, renderer.render([&] { ui::draw_grid_figure(config.task, cells, 3, title); }));
    std::printf("%s\nwrote %s (%dx%d)\n", title.c_str(), out_.c_str(), w, h);
    return 0;
  }

  std::string model_, policy_, pose_, presets_, out_, size_;
  bool all_cases_ = false;
  int case_ = 0;
  unsigned long long seed_ = 1;
  RunFlags run_flags_;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_render(CLI::App& app) { return std::make_unique<RenderCommand>(app); }

}  // namespace rodcarry
