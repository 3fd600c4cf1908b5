#pragma once
// The real window: GLFW with Dear ImGui's GLFW and OpenGL3 backends.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ui/wheel_input.h"

namespace rodcarry::ui {

struct WindowResult {
  int frames = 0;
  double seconds = 0;
};

// What a frame callback may ask of the window it draws in.
struct WindowFrame {
  int width = 0, height = 0;  // framebuffer pixels
  // The first connected gamepad's state (GLFW's joystick API, a joystick
  // with a gamepad mapping), or none.
  std::optional<GamepadState> gamepad;
  // Set by the callback to receive this frame's pixels once it is rendered
  // (RGBA, top row first), e.g. for a screenshot or a recording.
  std::function<void(const std::vector<uint8_t>& rgba, int width, int height)> on_pixels;
  bool calm = false;  // set by the callback: nobody acts, fewer frames will do (frame_period)
};

// True when a display is available to open a window on.
bool display_available();

// The first window size: `width` × `height` when both are set, else
// 1280 × 800 shrunk to fit the monitor's work area (0 × 0: no monitor known).
// At a UI scale above 1 the default size grows with it (1280 × 800 × scale),
// within the work area, so that the panels keep their room.
void fit_window(int& width, int& height, int work_w, int work_h, float ui_scale = 1.f);

// Frame pacing: seconds between frames. 1/60 while the window has the
// focus or a frame's pixels are wanted (a screenshot, a recording); 1/8
// (kCalmFps) while it is calm (App::calm: training runs and nobody has touched mouse or
// keys for a second), focused or not; 1/15 when it is not focused and not
// calm; 1/4 when it is minimised. A window nobody acts
// in takes little from the learner; an input or a regained focus draws at
// once.
// Frames a second while calm (nobody acts while training runs): few enough
// that the learner's two threads, which meet at every update, rarely wait
// on a frame; enough for the curves and the scene to move on.
constexpr double kCalmFps = 8;
double frame_period(bool focused, bool iconified, bool wants_pixels, bool calm = false);

// Opens a window and calls `draw` every frame (between NewFrame and Render)
// until it returns false, the window is closed or `stop` is set. Width and
// height 0 fit the window to the primary monitor's work area. Throws
// std::runtime_error when GLFW or OpenGL cannot start.
WindowResult run_window(const std::string& title, int width, int height,
                        const std::function<bool(WindowFrame&)>& draw,
                        const std::atomic<bool>& stop, float ui_scale = 1.f);

}  // namespace rodcarry::ui
