// `rodcarry render`: runs one episode (or the presets) and writes its figure as
// a PNG, its video as an MP4 (--video), or a value map (--value-map), with no
// display needed (OSMesa).
#include <cstdio>

#include "app/commands.h"
#include "core/learn/model_policy.h"
#include "core/learn/value_map.h"
#include "core/sim/assets.h"
#include "core/sim/error.h"
#include "core/sim/evaluator.h"
#include "core/sim/files.h"
#include "core/sim/presets.h"
#include "ui/offscreen.h"
#include "ui/trajectory_figure.h"
#include "ui/video.h"

namespace rodcarry {
namespace {

class RenderCommand : public Command {
 public:
  explicit RenderCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "render", "run an episode and write its figure (PNG), video (MP4) or value map")) {
    auto* model = sub_->add_option("--model", model_,
                                   "a run directory (its final model) or a model directory")
                      ->check(non_empty());
    auto* policy = sub_->add_option("--policy", policy_, "built-in policy: random")
                       ->check(CLI::IsMember({"random"}));
    model->excludes(policy);
    auto* kase = sub_->add_option("--case", case_, "the K-th start (1-based) of the presets")
                     ->check(integer_in(1, 1000000));
    auto* pose = sub_->add_option("--pose", pose_,
                                  "start x,y,phi[,th1,th2] (angles in rad, or in degrees as 90deg)")
                     ->check(non_empty());
    kase->excludes(pose);
    auto* all =
        sub_->add_flag("--all-cases", all_cases_, "every start of the presets file, as a grid");
    all->excludes(kase);
    all->excludes(pose);
    sub_->add_option("--presets", presets_,
                     "presets file for --case and --all-cases (default: the shipped cases)")
        ->check(non_empty());
    sub_->add_option("--out", out_, "PNG file to write")->check(non_empty());
    sub_->add_option("--video", video_,
                     "MP4 file to write instead: the episode at 20 frames/s (through ffmpeg)")
        ->check(non_empty());
    sub_->add_option("--value-map", map_,
                     "a value map instead: robot1 | robot2 | dq | action1 | action2 (greedy "
                     "actions), at the pose's rod angle "
                     "and headings")
        ->check(non_empty());
    sub_->add_option("--size", size_, "image size WxH")->check(non_empty());
    sub_->add_option("--seed", seed_,
                     "seed of --starts, of the random policy and of the perturbations")
        ->check(seed_value());
    run_flags_.add_to(sub_);
    flags_.add_to(sub_);
  }

  int run() override {
    if (out_.empty() == video_.empty())
      throw InputError("render: give --out FILE.png or --video FILE.mp4 (one of them)");
    if (!out_.empty()) check_output_file("--out", out_, ".png");
    const bool random_start = case_ == 0 && pose_.empty() && !all_cases_;
    if (random_start && sub_->get_option("--starts")->count() == 0)
      throw InputError(
          "render: give --case K, --all-cases, --pose x,y,phi[,th1,th2] or --starts "
          "paper|any|tight");
    int w = 0, h = 0;
    // (--all-cases: the default size depends on how many presets there are, below.)
    const std::string fallback = !map_.empty()     ? "1100x1000"
                                 : !video_.empty() ? "1280x720"
                                                   : "1200x1000";
    ui::parse_size(size_.empty() ? fallback : size_, w, h);
    const Config config = flags_.resolve();
    EvalOptions opt;
    opt.seed = seed_;
    opt.keep_trajectories = true;
    run_flags_.apply(opt);
    if (!map_.empty()) return value_map(config, w, h);
    if (all_cases_) return grid(config, w, h, opt);
    std::string where;
    opt.trials = 1;
    opt.threads = 1;
    if (case_ > 0) {
      const std::string file = presets_file();
      const auto presets = load_presets(file, config.task);
      if (case_ > int(presets.size()))
        throw InputError("--case " + std::to_string(case_) + ": " + file + " has cases 1 to " +
                         std::to_string(presets.size()));
      opt.starts = {presets[size_t(case_ - 1)].start};
      where = "case " + std::to_string(case_) + " (" + presets[size_t(case_ - 1)].name + ")";
    } else if (!pose_.empty()) {
      opt.starts = {checked_pose(pose_, config.task)};
      where = "pose " + pose_;
    } else {
      where = std::string(name_of(opt.distribution)) + " start of seed " + std::to_string(seed_);
    }
    std::unique_ptr<ui::VideoWriter> video;
    if (!video_.empty())
      video = std::make_unique<ui::VideoWriter>(video_, w, h, 20);  // checks path and ffmpeg first
    const std::unique_ptr<Policy> policy = make_policy(model_, policy_, config.task);
    const EvalResult r = evaluate(config.task, *policy, opt);
    const TrialResult& trial = r.per_trial.front();
    const bool q = policy->has_q() && policy->controllers() == 2;
    const std::string title =
        policy_label(*policy) + " policy, " + where + ": " + ui::trial_summary(trial, q);
    ui::OffscreenRenderer renderer(w, h);
    if (video) {
      for (int step = 0; step <= trial.steps && !stop_requested(); ++step)
        video->add(
            renderer.render([&] { ui::draw_trajectory_frame(config.task, trial, step, title); }));
      if (stop_requested()) return 130;  // the unfinished video is removed
      video->finish();
      std::printf("%s\nwrote %s (%dx%d, %d frames at 20 frames/s)\n", title.c_str(), video_.c_str(),
                  w, h, video->frames());
      return 0;
    }
    ui::write_png(out_, w, h,
                  renderer.render([&] { ui::draw_trajectory_figure(config.task, trial, title); }));
    std::printf("%s\nwrote %s (%dx%d)\n", title.c_str(), out_.c_str(), w, h);
    return 0;
  }

 private:
  std::string presets_file() const {
    return presets_.empty() ? asset_path("presets/cases.toml") : presets_;
  }

  // Every preset in a grid (3 columns up to 9 presets, else about square), each cell titled with
  // its outcome.
  int grid(const Config& config, int w, int h, EvalOptions opt) {
    const std::string file = presets_file();
    const auto presets = load_presets(file, config.task);
    const int n = int(presets.size()), cols = ui::grid_columns(n);
    if (size_.empty())
      ui::grid_default_size(n, !video_.empty(), file, w, h);
    else
      ui::check_grid_size(n, w, h, size_, file);
    std::unique_ptr<ui::VideoWriter> video;
    if (!video_.empty()) video = std::make_unique<ui::VideoWriter>(video_, w, h, 20);
    const std::unique_ptr<Policy> policy = make_policy(model_, policy_, config.task);
    opt.trials = int(presets.size());
    for (const auto& p : presets) opt.starts.push_back(p.start);
    const EvalResult r = evaluate(config.task, *policy, opt);
    std::vector<ui::GridCell> cells;
    const bool q = policy->has_q() && policy->controllers() == 2;
    int longest = 0;
    for (size_t i = 0; i < presets.size(); ++i) {
      cells.push_back({&r.per_trial[i], std::to_string(i + 1) + ". " + presets[i].name + "\n" +
                                            ui::trial_summary(r.per_trial[i], q)});
      longest = std::max(longest, r.per_trial[i].steps);
    }
    // The shipped cases by their name, not by where this machine keeps them; a user's file as
    // given.
    const std::string which =
        presets_.empty() ? "case-study starts" : (n == 1 ? "start of " : "starts of ") + presets_;
    const std::string title =
        policy_label(*policy) + " policy on the " + std::to_string(presets.size()) + " " + which +
        ": " + std::to_string(r.success) + (r.success == 1 ? " success" : " successes");
    ui::OffscreenRenderer renderer(w, h);
    if (video) {
      for (int step = 0; step <= longest && !stop_requested(); ++step)
        video->add(renderer.render(
            [&] { ui::draw_grid_frame(config.task, cells, cols, step, title, presets_); }));
      if (stop_requested()) return 130;
      video->finish();
      std::printf("%s\nwrote %s (%dx%d, %d frames at 20 frames/s)\n", title.c_str(), video_.c_str(),
                  w, h, video->frames());
      return 0;
    }
    ui::write_png(out_, w, h, renderer.render([&] {
      ui::draw_grid_figure(config.task, cells, cols, title, {}, presets_);
    }));
    std::printf("%s\nwrote %s (%dx%d)\n", title.c_str(), out_.c_str(), w, h);
    return 0;
  }

  // A value map at the pose's (or case's) rod angle and headings.
  int value_map(const Config& config, int w, int h) {
    MapKind kind;
    if (map_ == "robot1")
      kind = MapKind::Robot1;
    else if (map_ == "robot2")
      kind = MapKind::Robot2;
    else if (map_ == "dq")
      kind = MapKind::DeltaQ;
    else if (map_ == "action" || map_ == "action1")
      kind = MapKind::Action;
    else if (map_ == "action2")
      kind = MapKind::Action2;
    else
      throw InputError("--value-map " + map_ +
                       ": expected robot1, robot2, dq, action1 (or action) or action2");
    if (!video_.empty())
      throw InputError("--value-map writes a PNG: give --out FILE.png, not --video");
    if (model_.empty())
      throw InputError("--value-map needs --model PATH (a random policy has no values)");
    InitialCondition ic;
    if (case_ > 0) {
      const auto presets = load_presets(presets_file(), config.task);
      if (case_ > int(presets.size()))
        throw InputError("--case " + std::to_string(case_) + ": the presets have cases 1 to " +
                         std::to_string(presets.size()));
      ic = presets[size_t(case_ - 1)].start;
    } else if (!pose_.empty()) {
      ic = checked_pose(pose_, config.task);
    } else {
      throw InputError(
          "--value-map needs --case K or --pose x,y,phi[,th1,th2] (its rod angle and headings)");
    }
    const std::unique_ptr<Policy> policy = make_policy(model_, "", config.task);
    auto& mp = static_cast<ModelPolicy&>(*policy);
    ValueMapRequest req;
    req.kind = kind;
    req.phi = ic.phi, req.theta1 = ic.theta1, req.theta2 = ic.theta2;
    const ValueMap m = compute_value_map(mp, config.task, req);
    char title[256];
    std::snprintf(title, sizeof title,
                  "%s model: %s over the rod centre, at rod angle %.0f°, headings %.0f° and %.0f°",
                  policy_label(mp).c_str(), map_kind_name(kind), ic.phi * 180 / kPi,
                  ic.theta1 * 180 / kPi, ic.theta2 * 180 / kPi);
    ui::OffscreenRenderer renderer(w, h);
    ui::write_png(out_, w, h, renderer.render([&] {
      ui::draw_value_map_figure(config.task, m, ic.x, ic.y, title);
    }));
    // The time goes to the terminal, not into the figure: the same map is the same image.
    std::printf("%s (computed in %.0f ms)\nwrote %s (%dx%d)\n", title, m.seconds * 1000,
                out_.c_str(), w, h);
    return 0;
  }

  std::string model_, policy_, pose_, presets_, out_, size_, video_, map_;
  bool all_cases_ = false;
  int case_ = 0;
  unsigned long long seed_ = 1;
  RunFlags run_flags_;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_render(CLI::App& app) { return std::make_unique<RenderCommand>(app); }

}  // namespace rodcarry
