// `rodcarry train`: trains one learner in a run directory (docs/design.md §7,
// core/sim/run_dir.h, core/learn/run.h).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/report_util.h"
#include "core/learn/run.h"
#include "core/sim/active_clock.h"
#include "core/sim/error.h"

namespace rodcarry {
namespace {

class TrainCommand : public Command {
 public:
  explicit TrainCommand(CLI::App& app)
      : Command(app.add_subcommand("train", "train a learner; writes a run directory")) {
    sub_->add_option("--algo", algo_, "homogeneous | heterogeneous | centralized")
        ->check(CLI::IsMember(names_vector<Algo>()));
    sub_->add_option("--seed", seed_, "seed")->check(seed_value());
    auto* steps = sub_->add_option("--steps", steps_, "interactions to train for")
                      ->check(integer_in(1, kMaxInteractions));
    auto* eps = sub_->add_option("--episodes", episodes_, "episodes to train for")
                    ->check(integer_in(1, 1000000000LL));
    steps->excludes(eps);
    auto* out =
        sub_->add_option("--out", out_, "run directory (default runs/<algo>__<seed>__<time>)")
            ->check(non_empty());
    auto* resume = sub_->add_option("--resume", resume_,
                                    "continue the run in this directory from its newest checkpoint")
                       ->check(non_empty());
    resume->excludes(out);
    sub_->add_flag("--force", force_,
                   "with --out: start over a run none of whose checkpoints resumes (the old run "
                   "is moved to DIR.replaced-<time> unless it holds no model)");
    flags_.add_to(sub_);
  }

  int run() override {
    const bool tty = isatty(fileno(stdout));
    RunSetup setup;
    setup.force = force_;
    setup.stop = &stop_requested();
    setup.say = [tty](const std::string& text) {
      std::printf("%s%s\n", tty ? "\n" : "", text.c_str());
      std::fflush(stdout);
    };
    const Algo algo = parse_or_throw<Algo>(algo_.empty() ? "homogeneous" : algo_, "--algo");
    auto lengths = [&](Config& c) {
      if (steps_ > 0) {
        c.train.steps = steps_;
        c.train.episodes = 0;
      }
      if (episodes_ > 0) c.train.episodes = episodes_;
    };
    std::unique_ptr<Run> run;
    if (!resume_.empty()) {
      if (!flags_.file.empty())
        throw InputError("--resume " + resume_ +
                         ": the run's own config.toml is used; drop --config");
      setup.dir = resume_;
      run = Run::resume(setup, [&](Config& c) {
        for (const auto& a : flags_.sets) apply_override(c, a);
        if (!algo_.empty() && algo != c.train.algo)
          throw InputError("--algo " + algo_ + " differs from the run's algorithm " +
                           name_of(c.train.algo));
        lengths(c);
      });
      if (run->resumed_from().empty()) {
        std::printf("starting %s over\n", resume_.c_str());
      } else if (run->final_outdated()) {
        run->rewrite_final();  // says what final/ holds now
        if (run->lag_changed())
          std::printf(
              "%s is complete at %lld interactions: final/ rebuilt for train.ensemble_lag = %lld, "
              "nothing trained\n",
              resume_.c_str(), (long long)run->trainer().interactions(),
              (long long)run->config().train.ensemble_lag);
        else
          std::printf(
              "%s is complete at %lld interactions: final/ rebuilt from %s (final/ was missing, "
              "damaged or older), "
              "nothing trained\n",
              resume_.c_str(), (long long)run->trainer().interactions(),
              run->resumed_from().c_str());
        return 0;
      } else if (run->done()) {
        std::printf(
            "%s is complete at %lld interactions; give --steps or --episodes to train further\n",
            resume_.c_str(), (long long)run->trainer().interactions());
        return 0;
      } else {
        std::printf("resuming %s from %s (%lld interactions%s, %lld episodes)\n", resume_.c_str(),
                    run->resumed_from().c_str(), (long long)run->trainer().interactions(),
                    run->members() > 1
                        ? (" per member, " + std::to_string(run->members()) + " members").c_str()
                        : "",
                    (long long)run->total_episodes());
      }
    } else {
      if (algo_.empty()) throw InputError("train: --algo is required (" + names_list<Algo>() + ")");
      Config config = flags_.resolve();
      for (const auto& a : flags_.sets)
        if (a.rfind("train.algo=", 0) == 0 && config.train.algo != algo)
          throw InputError("--set " + a + " contradicts --algo " + algo_ + " (give one of them)");
      config.train.algo = algo;
      lengths(config);
      validate(config);
      setup.dir = out_.empty() ? default_run_dir("runs", "", algo, seed_) : out_;
      if (out_.empty()) {
        std::error_code ec;
        std::filesystem::create_directories("runs", ec);
      }
      run = Run::create(config, seed_, setup);
    }
    const Config& config = run->config();
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    // The rate and the ETA leave out the seconds the process spent stopped
    // (Ctrl-Z, SIGSTOP): they are what the training does while it runs.
    const RunRate rate;
    double last_print = -1;
    const int64_t start_steps = run->trainer().interactions();
    const auto report = [&](const Run& at) {
      const double real = seconds();
      if (real - last_print < (tty ? 0.5 : 10.0)) return;
      last_print = real;
      const EpisodeRow& r = at.recent().back();
      const double total =
          config.train.episodes > 0 ? double(config.train.episodes) : double(config.train.steps);
      const double done = config.train.episodes > 0 ? double(r.episode) : double(r.step);
      const double start = config.train.episodes > 0 ? 0.0 : double(start_steps);
      const double eta = rate.eta(done - start, total - done);
      const std::string eta_text = std::isfinite(eta) ? fixed(eta, 0) + " s" : "?";
      std::printf(
          "%sstep %lld  episode %lld  success(100) %.2f  eps %.3f  loss %.4g  %.0f steps/s  ETA "
          "%s%s",
          tty ? "\r" : "", (long long)r.step, (long long)r.episode, at.success100(), r.epsilon,
          r.loss, rate.per_second(double(r.step - start_steps)), eta_text.c_str(),
          tty ? "   " : "\n");
      std::fflush(stdout);
    };
    try {
      run->train(report);  // the one training loop: to the end or a signal, then finish()
    } catch (const TrainingDiverged& e) {
      std::fprintf(stderr, "%srodcarry: training stopped: %s in %s/checkpoints\n", tty ? "\n" : "",
                   e.what(), run->dir().c_str());
      return 1;  // no final/ model: its weights are not finite
    }
    if (run->interrupted())
      std::printf("\ninterrupted: checkpoint at step %lld saved in %s\n",
                  (long long)run->trainer().interactions(), run->dir().c_str());
    if (config.train.select_every > 0 && run->best_rate() >= 0)
      std::printf("best validation model: step %lld, greedy success %.3f, in %s/best\n",
                  (long long)run->best_at(), run->best_rate(), run->dir().c_str());
    if (run->members() > 1)
      std::printf(
          "%strained %s: %d members of %lld interactions each (%lld in all), %lld episodes in %.1f "
          "s; their "
          "ensemble in %s/final\n",
          tty ? "\n" : "", name_of(config.train.algo), run->members(),
          (long long)run->trainer().interactions(), (long long)run->total_interactions(),
          (long long)run->total_episodes(), seconds(), run->dir().c_str());
    else
      std::printf(
          "%strained %s for %lld interactions, %lld episodes in %.1f s; model in %s/final\n",
          tty ? "\n" : "", name_of(config.train.algo), (long long)run->trainer().interactions(),
          (long long)run->total_episodes(), seconds(), run->dir().c_str());
    // Stopped by Ctrl-C or SIGTERM: saved and resumable, but not the training
    // asked for, so a script's `train && eval` does not go on (exit 130).
    return run->interrupted() ? 130 : 0;
  }

 private:
  std::string algo_, out_, resume_;
  unsigned long long seed_ = 1;
  long long steps_ = 0, episodes_ = 0;
  bool force_ = false;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_train(CLI::App& app) { return std::make_unique<TrainCommand>(app); }

}  // namespace rodcarry
