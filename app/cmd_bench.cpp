// `rodcarry bench env|learner`: throughput figures measured in one run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/commands.h"
#include "app/gui_common.h"
#include "core/learn/dqn.h"
#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/learn/session.h"
#include "core/learn/snapshot.h"
#include "core/learn/trainer.h"
#include "core/learn/value_map.h"
#include "core/sim/assets.h"
#include "core/sim/bench.h"
#include "core/sim/presets.h"
#include "ui/window.h"

namespace rodcarry {
namespace {

class BenchCommand : public Command {
 public:
  explicit BenchCommand(CLI::App& app)
      : Command(app.add_subcommand("bench", "measure simulation and learning throughput")) {
    sub_->add_option("what", what_, "env | learner | gui")
        ->required()
        ->check(CLI::IsMember({"env", "learner", "gui"}));
    sub_->add_option("--algo", algo_, "learner to measure (bench learner, bench gui)")
        ->check(CLI::IsMember(names_vector<Algo>()));
    sub_->add_option("--seconds", seconds_, "measuring time")->check(number_in(0.1, 600));
    sub_->add_flag("--json", json_, "print one JSON object");
    sub_->add_option("--fps", fps_,
                     "bench gui: frames per second the UI draws (the window's cap is 60)")
        ->check(number_in(1, 240));
    sub_->add_flag("--acting", acting_,
                   "bench gui: every frame at --fps, as while a person acts (default: the "
                   "window's pacing, " +
                       std::to_string(int(ui::kCalmFps)) +
                       " frames/s once nobody has touched mouse or keys for 1 s; off-screen "
                       "nobody does, so calm from the first frame)");
    sub_->add_option("--learner-nice", learner_nice_,
                     "bench gui: the learner threads' nice value above the UI's (the app's: 5)")
        ->check(integer_in(0, 19));
    sub_->add_option("--map", map_,
                     "bench gui: the value map the scene shows while training (dq: the ΔQ map; "
                     "none)")
        ->check(CLI::IsMember({"dq", "none"}));
    flags_.add_to(sub_);
  }

  int run() override {
    Config config = flags_.resolve();
    if (what_ == "learner") return learner(config);
    if (what_ == "gui") return gui(config);
    const EnvBench b = bench_env(config.task, seconds_, &stop_requested());
    if (b.stopped) return interrupted();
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
    config.train.algo = parse_or_throw<Algo>(algo_, "--algo");
    config.train.steps = int64_t(1) << 36;
    Trainer trainer(config, 1);
    while (trainer.memories()[0]->size() <
           std::max<int64_t>(config.train.learning_starts, config.train.batch)) {
      if (stop_requested()) return interrupted();
      trainer.step();
    }
    const LoopTimes before = trainer.times();
    const int64_t steps0 = trainer.interactions();
    const auto t0 = std::chrono::steady_clock::now();
    double elapsed = 0;
    while (elapsed < seconds_) {
      if (stop_requested()) return interrupted();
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
    j["blas_kernel"] = blas_kernel();
    if (json_) {
      std::cout << j.dump() << "\n";
    } else {
      std::printf("%s training loop, batch %d, %d torch thread(s), %s:\n", algo_.c_str(),
                  config.train.batch, config.train.torch_threads, blas_kernel().c_str());
      std::printf("  env steps/s with learning:  %.0f (the original: about 12)\n",
                  j["env_steps_per_s_training"].get<double>());
      std::printf("  gradient updates/s:         %.1f\n", j["updates_per_s"].get<double>());
      std::printf("  time outside forward/backward (simulation, memory, glue): %.1f %%\n",
                  100 * j["share_outside_network"].get<double>());
    }
    return 0;
  }

  // Training throughput of the app's Session alone, then with the UI drawing
  // off-screen at --fps frames/s (60: the window's cap) on this thread: the ratio and the frame
  // times.
  int gui(const Config& config) {
    namespace fs = std::filesystem;
    setenv("LP_NUM_THREADS", "0", 0);
    const fs::path tmp =
        fs::temp_directory_path() / ("rodcarry-bench-gui-" + std::to_string(getpid()));
    fs::remove_all(tmp);
    int run_no = 0, calm_frames = 0;
    double frame_cpu_ms = 0;
    auto measure = [&](bool with_ui, FrameStats* stats) {
      SessionOptions so;
      so.learner_nice = learner_nice_;
      so.run_dir = (tmp / ("run" + std::to_string(++run_no))).string();
      Session session(config, so);
      session.load_model(shipped_model(Algo::Homogeneous));
      session.start();
      const Algo algo = parse_or_throw<Algo>(algo_, "--algo");
      session.command([&](PendingCommands& c) { c.start_training = algo; });
      // Past the replay warm-up, so that every step learns.
      for (auto s = session.snapshot(); s->interactions < 2 * config.train.learning_starts;
           s = session.snapshot()) {
        if (s->error) throw std::runtime_error("bench gui: " + s->error.message);
        if (stop_requested()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      const int64_t i0 = session.snapshot()->interactions;
      const auto t0 = std::chrono::steady_clock::now();
      if (with_ui) {
        ui::OffscreenRenderer renderer(1280, 800);
        ui::AppOptions options;
        // The value map shown (it follows the live episode's pose).
        options.overlay = map_ == "none" ? MapKind::None : MapKind::DeltaQ;
        ui::App app(session, config, options);
        const HeadlessResult r = run_headless(app, renderer, int(seconds_ * fps_) + 1, fps_,
                                              &stop_requested(), !acting_, seconds_);
        *stats = r.stats;
        calm_frames = r.calm_frames;
        frame_cpu_ms = r.cpu_ms_mean;
      } else {
        // In slices, so a Ctrl-C ends the measurement within a few milliseconds.
        const auto until = t0 + std::chrono::duration<double>(seconds_);
        while (std::chrono::steady_clock::now() < until && !stop_requested())
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = double(session.snapshot()->interactions - i0) / dt;
      session.stop();
      return rate;
    };
    pin_blas_threads();  // as the app does
    // Headless before and after the UI run, so a drift of the machine shows
    // in neither direction; the ratio is against their mean.
    FrameStats stats;
    const double plain1 = stop_requested() ? 0 : measure(false, nullptr);
    const double with_ui = stop_requested() ? 0 : measure(true, &stats);
    const double plain2 = stop_requested() ? 0 : measure(false, nullptr);
    const double plain = 0.5 * (plain1 + plain2);
    fs::remove_all(tmp);
    if (stop_requested()) return interrupted();
    // What one publish costs (a Snapshot copy) with a short and a long history.
    const double publish_10k = publish_us(10000), publish_500k = publish_us(500000);
    // One 64 × 64 value map of the shipped model (what the learner thread
    // computes when the pose or the networks change).
    const double map_ms = value_map_ms(config, 64);
    nlohmann::ordered_json j;
    j["algo"] = algo_;
    j["train_steps_per_s_headless"] = plain;
    j["train_steps_per_s_headless_runs"] = {plain1, plain2};
    j["train_steps_per_s_with_ui"] = with_ui;
    j["ratio"] = with_ui / plain;
    j["fps"] = fps_;
    j["acting"] = acting_;
    j["frames"] = stats.frames;
    j["calm_frames"] = calm_frames;
    j["frames_per_s"] = stats.frames / seconds_;
    j["frame_ms_mean"] = stats.mean;
    j["frame_ms_p50"] = stats.p50;
    j["frame_ms_p95"] = stats.p95;
    j["frame_ms_max"] = stats.max;
    j["frame_cpu_ms_mean"] = frame_cpu_ms;
    j["size"] = "1280x800";
    j["publish_us_10k_episodes"] = publish_10k;
    j["publish_us_500k_episodes"] = publish_500k;
    j["publish_ratio"] = publish_500k / publish_10k;
    j["value_map_shown"] = map_;
    j["learner_nice"] = learner_nice_;
    j["value_map_64_ms"] = map_ms;
    if (json_) {
      std::cout << j.dump() << "\n";
    } else {
      std::printf("%s training in the app's learner thread:\n", algo_.c_str());
      std::printf("  env steps/s, no UI:              %.0f (runs before and after: %.0f, %.0f)\n",
                  plain, plain1, plain2);
      std::printf("  env steps/s, UI drawing:          %.0f (ratio %.2f, target >= 0.85)\n",
                  with_ui, with_ui / plain);
      std::printf("  UI frames/s: %.1f (cap %.0f; %d of %d frames calm, at most %.0f/s%s)\n",
                  stats.frames / seconds_, fps_, calm_frames, stats.frames, ui::kCalmFps,
                  acting_ ? "; --acting: none" : "");
      std::printf(
          "  UI frame time ms: mean %.2f  p50 %.2f  p95 %.2f  max %.2f over %d frames (target p95 "
          "<= 33)\n",
          stats.mean, stats.p50, stats.p95, stats.max, stats.frames);
      std::printf(
          "  UI thread CPU per frame ms: mean %.2f (the rest of a frame it waited, mostly for a "
          "core)\n",
          frame_cpu_ms);
      std::printf(
          "  one snapshot publish: %.1f us with 10 k episodes of history, %.1f us with 500 k "
          "(ratio %.2f, target <= 2)\n",
          publish_10k, publish_500k, publish_500k / publish_10k);
      std::printf("  one 64 x 64 value map: %.1f ms (target <= 100); the UI above showed %s\n",
                  map_ms, map_ == "none" ? "no value map" : "the ΔQ map");
    }
    return 0;
  }

  // Microseconds per Snapshot copy (what the learner does at every publish),
  // with `episodes` points of synthetic history, a 500-step live episode and
  // 8 recorded ones.
  static double publish_us(size_t episodes) {
    Snapshot s;
    for (size_t i = 0; i < episodes; ++i)
      s.history.push({int64_t(i) * 160, float(i % 97), 0.5f, 0.01f, 0.05f, 3.0f, 0.02f * float(i)});
    EpisodeRecord live;
    live.frames.assign(501, Frame{});
    live.max_q.assign(500, {1.f, 2.f});
    live.action_q.assign(500 * 8, 1.f);
    s.live = live;
    for (int k = 0; k < 8; ++k) s.recorded.push_back(std::make_shared<const EpisodeRecord>(live));
    const int reps = 2000;
    const auto t0 = std::chrono::steady_clock::now();
    size_t sink = 0;
    for (int r = 0; r < reps; ++r) {
      auto copy = std::make_shared<Snapshot>(s);
      sink += copy->history.size();
    }
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
        reps;
    return sink > 0 ? us : 0.0;
  }

  // Milliseconds per n × n ΔQ value map of the shipped homogeneous model
  // (the median of 9).
  static double value_map_ms(const Config& config, int n) {
    ModelPolicy policy(load_model(shipped_model(Algo::Homogeneous)), config.task);
    ValueMapRequest r;
    r.kind = MapKind::DeltaQ;
    r.n = n;
    r.phi = 1.2, r.theta1 = 0.3, r.theta2 = -2.0;
    std::vector<double> ms;
    for (int k = 0; k < 9; ++k) {
      r.phi += 0.01;  // a new pose each time, as when the episode moves
      const auto t0 = std::chrono::steady_clock::now();
      const ValueMap m = compute_value_map(policy, config.task, r);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (m.value.size() != size_t(n) * size_t(n))
        throw std::runtime_error("bench gui: value map of the wrong size");
    }
    std::nth_element(ms.begin(), ms.begin() + 4, ms.end());
    return ms[4];
  }

  // A Ctrl-C or SIGTERM: no figures (a part of a measurement is not one).
  static int interrupted() {
    std::fprintf(stderr, "rodcarry: bench interrupted before it finished; no result\n");
    return 130;
  }

  std::string algo_ = "homogeneous";
  std::string map_ = "dq";
  int learner_nice_ = kAppLearnerNice;
  std::string what_;
  double seconds_ = 3.0;
  double fps_ = 60;
  bool json_ = false, acting_ = false;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_bench(CLI::App& app) { return std::make_unique<BenchCommand>(app); }

}  // namespace rodcarry
