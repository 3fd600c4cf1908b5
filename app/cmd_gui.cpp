// `rodcarry gui` (also `rodcarry` alone): the desktop app. The learner runs in
// a Session thread; this thread draws the UI in a GLFW window, or off-screen
// through OSMesa with --headless (which also reports frame times).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <thread>

#include "app/commands.h"
#include "app/gui_common.h"
#include "core/learn/dqn.h"
#include "core/learn/session.h"
#include "core/sim/assets.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/parse.h"
#include "core/sim/presets.h"
#include "ui/app.h"
#include "ui/fonts.h"
#include "ui/offscreen.h"
#include "ui/window.h"

namespace rodcarry {

namespace {
// A shipped asset's path as a user would type it: relative to the working
// directory when it lies under it (the status line and the model field show
// "assets/models/homogeneous", not the clone's absolute path).
std::string shown_path(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path cwd = std::filesystem::current_path(ec);
  if (ec) return path;
  const std::filesystem::path rel = std::filesystem::path(path).lexically_proximate(cwd);
  if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") return path;
  return rel.string();
}
}  // namespace

FrameStats frame_stats(std::vector<double> ms) {
  FrameStats f;
  if (ms.empty()) return f;
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  f.frames = int(ms.size());
  f.mean = sum / double(ms.size());
  f.p50 = ms[ms.size() / 2];
  f.p95 = ms[std::min(ms.size() - 1, size_t(double(ms.size()) * 0.95))];
  f.max = ms.back();
  return f;
}

HeadlessResult run_headless(ui::App& app, ui::OffscreenRenderer& renderer, int frames, double fps,
                            const std::atomic<bool>* stop, bool calm, double seconds) {
  HeadlessResult r;
  std::vector<double> ms;
  double cpu_ms = 0;
  auto thread_cpu_ms = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
  };
  auto next = std::chrono::steady_clock::now();
  const auto until = next + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(seconds));
  for (int i = 0; i < frames && !(stop && stop->load()) && !app.quit_requested(); ++i) {
    if (seconds > 0 && std::chrono::steady_clock::now() >= until) break;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_ms();
    renderer.render([&] { app.frame(); }, /*read_back=*/i == frames - 1);
    if (app.wants_pixels())
      app.take_pixels(renderer.read_back(), renderer.width(), renderer.height());
    cpu_ms += thread_cpu_ms() - c0;
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    double period = fps > 0 ? 1.0 / fps : 0;
    if (calm && app.calm()) {
      period = std::max(period, ui::frame_period(true, false, false, true));
      ++r.calm_frames;
    }
    if (period > 0) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(period));
      std::this_thread::sleep_until(next);
    }
  }
  // The last frame's pixels (read back even when the loop ended early).
  if (int(ms.size()) < frames) renderer.render([&] { app.frame(); }, true);
  r.stats = frame_stats(ms);
  if (!ms.empty()) r.cpu_ms_mean = cpu_ms / double(ms.size());
  return r;
}

namespace {

class GuiCommand : public Command {
 public:
  explicit GuiCommand(CLI::App& app)
      : Command(app.add_subcommand("gui", "the desktop app (the default command)")) {
    sub_->add_option("--model", model_,
                     "model or run directory to load at start (default: the homogeneous learner's "
                     "model in assets/models/index.toml)")
        ->check(non_empty());
    sub_->add_flag("--headless", headless_, "draw off-screen (OSMesa) instead of in a window");
    sub_->add_option("--frames", frames_, "frames to draw with --headless")
        ->check(integer_in(1, 1000000));
    sub_->add_option("--screenshot", screenshot_, "PNG of the last frame (--headless)")
        ->check(non_empty());
    sub_->add_option("--size", size_,
                     "window or image size WxH (default: fits the screen; 1280x800 headless)")
        ->check(non_empty());
    sub_->add_option("--train", train_, "start training this algorithm at launch (default: none)")
        ->check(CLI::IsMember({"homogeneous", "heterogeneous", "centralized", "none"}));
    sub_->add_option("--out", out_,
                     "directory of the first training run, started by --train or in the app "
                     "(default runs/gui__<algo>__<time>)")
        ->check(non_empty());
    sub_->add_option("--pose", pose_,
                     "open in placement mode at x,y,phi[,th1,th2] (angles in rad, or 90deg; may be "
                     "invalid: it is shown so)")
        ->check(non_empty());
    sub_->add_option("--fps", fps_, "frame rate cap of the headless loop (0: none)")
        ->check(number_in(0, 1000));
    sub_->add_option("--presets", presets_,
                     "presets file for the one-click cases (default: the shipped 9)")
        ->check(non_empty());
    sub_->add_option("--seed", seed_, "seed of training and of the shown starts")
        ->check(seed_value());
    sub_->add_option("--ui-scale", ui_scale_, "UI scale: 1, 1.25, 1.5 or 2")
        ->transform(CLI::Validator(
            [](std::string& text) -> std::string {
              // A number, so 1.0, 2.00 and 1.50 are the scales they equal.
              const auto v = parse_double(text);
              for (const char* s : {"1", "1.25", "1.5", "2"})
                if (v && *v == std::stod(s)) {
                  text = s;
                  return "";
                }
              return "'" + text + "' is not one of 1, 1.25, 1.5 or 2";
            },
            "1|1.25|1.5|2"));
    flags_.add_to(sub_);
  }

  int run() override {
    namespace fs = std::filesystem;
    int w = 0, h = 0;  // the window fits the screen unless --size says otherwise
    if (!size_.empty()) {
      // One range, said once: the app's layout needs 1280x720, an image at most 8192 a side.
      const std::string range =
          ": expected WxH from 1280x720 to 8192x8192 (the app needs at least 1280x720)";
      try {
        ui::parse_size(size_, w, h);
      } catch (const InputError&) {
        throw InputError("--size " + size_ + range);
      }
      if (w < 1280 || h < 720) throw InputError("--size " + size_ + range);
    }
    if (headless_) {
      if (size_.empty()) w = 1280, h = 800;
      if (!screenshot_.empty()) check_output_file("--screenshot", screenshot_, ".png");
    } else {
      if (!screenshot_.empty() || frames_ > 0)
        throw InputError("--frames and --screenshot need --headless");
      if (!ui::display_available())
        throw InputError(
            "no display (DISPLAY is not set): run `rodcarry gui --headless --frames N --screenshot "
            "FILE.png`, or under xvfb-run");
    }
    const Config config = flags_.resolve();
    pin_blas_threads();  // its spinning workers would take the UI's core
    std::optional<InitialCondition> place;
    if (!pose_.empty()) place = parse_pose(pose_);  // shown even when invalid: that is the point
    // --train: whether to train at launch, and which learner (also the
    // default of the app's training panel).
    const bool train = !(train_.empty() || train_ == "none");
    const Algo train_algo = train ? parse_or_throw<Algo>(train_, "--train") : Algo::Homogeneous;
    // --out without --train: the directory of the first run started in the app (Start training).
    SessionOptions so;
    so.seed = seed_;
    so.run_dir = out_;
    so.learner_nice = kAppLearnerNice;
    Session session(config, so);
    const std::string model =
        model_.empty() ? shown_path(shipped_model(Algo::Homogeneous)) : model_;
    session.load_model(model);  // InputError (exit 2) for a bad model
    ui::AppOptions ao;
    ao.presets_file = presets_.empty() ? shown_path(asset_path("presets/cases.toml")) : presets_;
    (void)load_presets(ao.presets_file,
                       config.task);  // a broken file: exit 2 before anything starts
    if (!presets_.empty())
      ao.cases_heading = "cases of " + std::filesystem::path(presets_).filename().string() + ":";
    ao.default_algo = train_algo;
    ao.model_dir = model;
    ao.ui_scale = ui_scale_ == "2" ? 3 : ui_scale_ == "1.5" ? 2 : ui_scale_ == "1.25" ? 1 : 0;
    session.start();
    std::atomic<bool>& stop = stop_requested();
    if (train) {
      session.command([train_algo](PendingCommands& c) { c.start_training = train_algo; });
      // Until the run is set up (its replay memory is allocated), so the frames show training.
      for (int i = 0;
           i < 2000 && !stop && !session.snapshot()->has_trainer && !session.snapshot()->error; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const auto s = session.snapshot();
      // A full disk or an I/O error is the machine's failure (exit 1), not bad input.
      if (!s->has_trainer && !stop && s->error.kind == SessionError::Kind::Io)
        throw IoError("training could not start: " + s->error.message);
      if (!s->has_trainer && !stop)
        throw InputError("training could not start: " + s->error.message);
    }

    if (headless_) {
      setenv("LP_NUM_THREADS", "0",
             0);  // llvmpipe rasterizes on this thread: the other core is the learner's
      ui::OffscreenRenderer renderer(w, h);
      ui::App app(session, config, ao);
      if (place) app.enter_placement(*place);
      const int frames = frames_ > 0 ? frames_ : 120;
      const HeadlessResult r = run_headless(app, renderer, frames, fps_, &stop);
      if (!app.message().empty()) std::printf("%s\n", app.message().c_str());
      const auto snap = session.snapshot();
      std::printf(
          "frames %d  frame time ms: mean %.2f  p50 %.2f  p95 %.2f  max %.2f  (%dx%d, OSMesa)\n",
          r.stats.frames, r.stats.mean, r.stats.p50, r.stats.p95, r.stats.max, w, h);
      std::string rate = snap->steps_per_s
                             ? std::to_string(int(*snap->steps_per_s + 0.5)) + " env steps/s"
                             : "no steps/s figure yet";
      std::printf("%s: %lld interactions, %lld episodes, %s\n", activity_name(snap->activity),
                  (long long)snap->interactions, (long long)snap->episodes, rate.c_str());
      if (!screenshot_.empty()) {
        ui::write_png(screenshot_, w, h, renderer.render([&] { app.frame(); }, true));
        std::printf("wrote %s (%dx%d)\n", screenshot_.c_str(), w, h);
      }
    } else {
      ui::WindowResult r;
      try {
        std::unique_ptr<ui::App> app;
        r = ui::run_window(
            "rodcarry", w, h,
            [&](ui::WindowFrame& f) {
              if (!app) {
                app = std::make_unique<ui::App>(session, config, ao);
                if (place) app->enter_placement(*place);
              }
              app->set_gamepad(f.gamepad);
              app->frame();
              f.calm = app->calm();
              if (app->wants_pixels())
                f.on_pixels = [&](const std::vector<uint8_t>& rgba, int pw, int ph) {
                  app->take_pixels(rgba, pw, ph);
                };
              return !app->quit_requested();
            },
            stop, ui::kUiScales[ao.ui_scale]);
      } catch (const std::runtime_error& e) {
        session.stop();
        std::fprintf(stderr, "rodcarry: %s\n", e.what());
        return 1;
      }
      std::printf("window closed after %d frames (%.1f s, %.1f frames/s)\n", r.frames, r.seconds,
                  r.seconds > 0 ? r.frames / r.seconds : 0.0);
    }
    const Activity last_activity = session.snapshot()->activity;
    const auto t0 = std::chrono::steady_clock::now();
    session.stop();  // saves a checkpoint and final/ of a training run
    const double stop_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto snap = session.snapshot();
    std::printf("learner stopped in %.2f s (it was %s)%s%s\n", stop_s, activity_name(last_activity),
                snap->run_dir.empty() ? "" : "; run saved in ", snap->run_dir.c_str());
    return stop_requested() ? 130 : 0;  // ended by Ctrl-C or SIGTERM, not by its window
  }

 private:
  std::string model_, screenshot_, size_, train_, out_, pose_, presets_, ui_scale_ = "1";
  bool headless_ = false;
  int frames_ = 0;
  double fps_ = 60;
  unsigned long long seed_ = 1;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_gui(CLI::App& app) { return std::make_unique<GuiCommand>(app); }

}  // namespace rodcarry
