#pragma once
// The headless app loop, shared by `rodcarry gui --headless` and `bench gui`.
#include <atomic>
#include <vector>

#include "ui/app.h"
#include "ui/offscreen.h"

namespace rodcarry {

// The learner threads' nice value above the UI's, in the app and in bench
// gui (SessionOptions::learner_nice; docs/app.md, "Frame rate").
constexpr int kAppLearnerNice = 5;

struct FrameStats {
  int frames = 0;
  double mean = 0, p50 = 0, p95 = 0, max = 0;  // milliseconds of UI-thread work per frame
};
FrameStats frame_stats(std::vector<double> ms);

struct HeadlessResult {
  FrameStats stats;
  double cpu_ms_mean = 0;  // the UI thread's CPU time per frame (the rest of a frame's time it
                           // waited for a core)
  int calm_frames = 0;     // frames drawn at the calm rate
};

// Draws `frames` frames of the app off-screen, at most `fps` a second (0: no
// cap); each frame's time is the UI thread's work: building the UI, drawing
// it and waiting for the GL to finish. With `calm` the pacing is the
// window's: a calm app (App::calm) at most 10 frames a second; `seconds` > 0
// ends the loop after that long, however many frames that was.
HeadlessResult run_headless(ui::App& app, ui::OffscreenRenderer& renderer, int frames, double fps,
                            const std::atomic<bool>* stop, bool calm = false, double seconds = 0);

}  // namespace rodcarry
