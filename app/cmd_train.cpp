// `rodcarry train`: trains one learner and writes a run directory (SPEC §5):
// config.toml, progress.csv, checkpoints/step_<N>/, final/.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "app/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/evaluator.h"
#include "core/model_policy.h"
#include "core/trainer.h"

#include <nlohmann/json.hpp>

namespace rodcarry {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

class TrainCommand : public Command {
 public:
  explicit TrainCommand(CLI::App& app)
      : Command(app.add_subcommand("train", "train a learner; writes a run directory")) {
    sub_->add_option("--algo", algo_, "homogeneous | heterogeneous | centralized")
        ->check(CLI::IsMember({"homogeneous", "heterogeneous", "centralized"}));
    sub_->add_option("--seed", seed_, "seed")->check(CLI::NonNegativeNumber);
    auto* steps = sub_->add_option("--steps", steps_, "interactions to train for")->check(CLI::Range(1LL, 100000000000LL));
    auto* eps = sub_->add_option("--episodes", episodes_, "episodes to train for")->check(CLI::Range(1LL, 1000000000LL));
    steps->excludes(eps);
    auto* out = sub_->add_option("--out", out_, "run directory (default runs/<algo>__<seed>__<time>)");
    auto* resume = sub_->add_option("--resume", resume_, "continue the run in this directory from its newest checkpoint");
    resume->excludes(out);
    flags_.add_to(sub_);
  }

  int run() override {
    namespace fs = std::filesystem;
    std::string checkpoint_dir;
    Config config;
    if (!resume_.empty()) {
      if (!flags_.file.empty()) throw InputError("--resume " + resume_ + ": the run's own config.toml is used; drop --config");
      if (!fs::is_regular_file(fs::path(resume_) / "config.toml") || !fs::is_regular_file(fs::path(resume_) / "progress.csv"))
        throw InputError("--resume " + resume_ + " is not a run directory (no config.toml and progress.csv)");
      config = load_config((fs::path(resume_) / "config.toml").string());
      for (const auto& a : flags_.sets) apply_override(config, a);
      if (!algo_.empty() && algo_ != config.train.algo)
        throw InputError("--algo " + algo_ + " differs from the run's algorithm " + config.train.algo);
      algo_ = config.train.algo;
      checkpoint_dir = newest_checkpoint(resume_);
      out_ = resume_;
    } else {
      if (algo_.empty()) throw InputError("train: --algo is required (homogeneous, heterogeneous or centralized)");
      config = flags_.resolve();
    }
    config.train.algo = algo_;
    if (steps_ > 0) {
      config.train.steps = steps_;
      config.train.episodes = 0;
    }
    if (episodes_ > 0) config.train.episodes = episodes_;
    validate(config);
    if (out_.empty()) {
      char stamp[32];
      const std::time_t now = std::time(nullptr);
      std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
      out_ = "runs/" + algo_ + "__" + std::to_string(seed_) + "__" + stamp;
    }
    if (checkpoint_dir.empty()) {
      if (fs::exists(out_) && !fs::is_directory(out_)) throw InputError("--out " + out_ + " is a file, not a directory");
      if (fs::exists(fs::path(out_) / "progress.csv"))
        throw InputError("--out " + out_ + " already holds a run (continue it with --resume)");
      std::error_code ec;
      fs::create_directories(out_, ec);
      if (ec || access(out_.c_str(), W_OK) != 0) throw InputError("--out " + out_ + " is not writable");
    }
    Trainer trainer(config, seed_);
    if (!checkpoint_dir.empty()) {
      trainer.load_checkpoint(checkpoint_dir);
      if (trainer.done()) {
        std::printf("%s is complete at %lld interactions; give --steps or --episodes to train further\n",
                    out_.c_str(), (long long)trainer.interactions());
        return 0;
      }
      keep_progress_until(fs::path(out_) / "progress.csv", trainer.episodes());
      std::printf("resuming %s from %s (%lld interactions, %lld episodes)\n", out_.c_str(), checkpoint_dir.c_str(),
                  (long long)trainer.interactions(), (long long)trainer.episodes());
    }
    write_file_atomically((fs::path(out_) / "config.toml").string(), to_toml(config));

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::ofstream csv(fs::path(out_) / "progress.csv", checkpoint_dir.empty() ? std::ios::trunc : std::ios::app);
    if (checkpoint_dir.empty()) csv << progress_header() << "\n";
    const bool tty = isatty(fileno(stdout));
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<int> last100;
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    double last_print = -1;
    auto report = [&](const EpisodeRow& r) {
      csv << progress_line(r) << "\n";
      last100.push_back(r.success);
      if (last100.size() > 100) last100.erase(last100.begin());
      const double s = seconds();
      if (s - last_print < (tty ? 0.5 : 10.0)) return;
      last_print = s;
      double rate = 0;
      for (int x : last100) rate += x;
      rate /= last100.size();
      const double total = config.train.episodes > 0 ? double(config.train.episodes) : double(config.train.steps);
      const double done = config.train.episodes > 0 ? double(r.episode) : double(r.step);
      const double sps = r.step / std::max(1e-9, s);
      std::printf("%sstep %lld  episode %lld  success(100) %.2f  eps %.3f  loss %.4g  %.0f steps/s  ETA %.0f s%s",
                  tty ? "\r" : "", (long long)r.step, (long long)r.episode, rate, r.epsilon, r.loss, sps,
                  (total - done) / std::max(1e-9, done) * s, tty ? "   " : "\n");
      std::fflush(stdout);
    };
    // Validation: greedy success on starts of train.select_seed (not the
    // seeds success is reported on); the best model so far goes to best/.
    const TrainConfig& tc = config.train;
    double best_rate = -1;
    int64_t best_at = 0, next_select = tc.select_every;
    if (tc.select_every > 0 && !checkpoint_dir.empty()) {
      std::ifstream in(fs::path(out_) / "best" / "selection.json");
      try {
        const auto j = nlohmann::json::parse(in);
        best_rate = j.at("success_rate").get<double>();
        best_at = j.at("interactions").get<int64_t>();
      } catch (const std::exception&) {
      }
      next_select = (trainer.interactions() / tc.select_every + 1) * tc.select_every;
    }
    auto select = [&] {
      ModelPolicy policy(trainer.model_copy(), config.task);
      EvalOptions opt;
      opt.trials = tc.select_trials;
      opt.seed = uint64_t(tc.select_seed);
      opt.distribution = parse_start_distribution(tc.starts, "train.starts");
      const EvalResult r = evaluate(config.task, policy, opt);
      const bool better = r.success_rate > best_rate;
      if (better) {
        best_rate = r.success_rate;
        best_at = trainer.interactions();
        const fs::path dir = fs::path(out_) / "best";
        trainer.save(dir.string());
        nlohmann::ordered_json j;
        j["interactions"] = best_at;
        j["success_rate"] = best_rate;
        j["trials"] = tc.select_trials;
        j["seed"] = tc.select_seed;
        write_file_atomically((dir / "selection.json").string(), j.dump(2) + "\n");
      }
      std::printf("%svalidation at step %lld: greedy success %.3f on %d starts (seed %lld)%s\n", tty ? "\n" : "",
                  (long long)trainer.interactions(), r.success_rate, tc.select_trials, (long long)tc.select_seed,
                  better ? ", best so far" : "");
      std::fflush(stdout);
    };
    auto checkpoint = [&](int64_t n) {
      csv.flush();
      trainer.save_checkpoint((fs::path(out_) / "checkpoints" / ("step_" + std::to_string(n))).string());
    };
    try {
      trainer.run(&g_stop, report, checkpoint, [&] {
        if (tc.select_every > 0 && trainer.interactions() >= next_select) {
          select();
          next_select += tc.select_every;
        }
      });
    } catch (const TrainingDiverged& e) {
      csv.flush();
      std::fprintf(stderr, "%srodcarry: training stopped: %s in %s/checkpoints\n", tty ? "\n" : "", e.what(),
                   out_.c_str());
      return 1;  // no final/ model: its weights are not finite
    }
    csv.flush();
    if (g_stop) {
      checkpoint(trainer.interactions());
      std::printf("\ninterrupted: checkpoint at step %lld saved in %s\n", (long long)trainer.interactions(), out_.c_str());
    }
    trainer.save_checkpoint((fs::path(out_) / "final").string());
    if (tc.select_every > 0 && !g_stop && trainer.interactions() != best_at) select();
    if (tc.select_every > 0 && best_rate >= 0)
      std::printf("best validation model: step %lld, greedy success %.3f, in %s/best\n", (long long)best_at, best_rate,
                  out_.c_str());
    std::printf("%strained %s for %lld interactions, %lld episodes in %.1f s; model in %s/final\n", tty ? "\n" : "",
                algo_.c_str(), (long long)trainer.interactions(), (long long)trainer.episodes(), seconds(), out_.c_str());
    return 0;
  }

 private:
  // The checkpoint with the most interactions among checkpoints/step_* and final/.
  static std::string newest_checkpoint(const std::string& run) {
    namespace fs = std::filesystem;
    std::string best;
    int64_t most = -1;
    auto consider = [&](const fs::path& d) {
      std::ifstream in(d / "trainer.json");
      if (!in) return;
      try {
        const auto j = nlohmann::json::parse(in);
        const int64_t n = j.at("interactions").get<int64_t>();
        if (n > most) most = n, best = d.string();
      } catch (const std::exception&) {
      }
    };
    if (fs::is_directory(fs::path(run) / "checkpoints"))
      for (const auto& e : fs::directory_iterator(fs::path(run) / "checkpoints")) consider(e.path());
    consider(fs::path(run) / "final");
    if (best.empty()) throw InputError("--resume " + run + " has no checkpoint to resume from");
    return best;
  }

  // Drops progress rows after the checkpoint (their training state is gone).
  static void keep_progress_until(const std::filesystem::path& csv, int64_t episodes) {
    std::ifstream in(csv);
    std::string line, kept;
    std::getline(in, line);
    kept = line + "\n";
    while (std::getline(in, line))
      if (!line.empty() && std::stoll(line.substr(0, line.find(','))) <= episodes) kept += line + "\n";
    in.close();
    write_file_atomically(csv.string(), kept);
  }

  std::string algo_, out_, resume_;
  unsigned long long seed_ = 1;
  long long steps_ = 0, episodes_ = 0;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_train(CLI::App& app) { return std::make_unique<TrainCommand>(app); }

}  // namespace rodcarry
