#pragma once
// The real window: GLFW with Dear ImGui's GLFW and OpenGL3 backends.
#include <atomic>
#include <functional>
#include <string>

namespace rodcarry::ui {

struct WindowResult {
  int frames = 0;
  double seconds = 0;
};

// True when a display is available to open a window on.
bool display_available();

// Opens a window and calls `draw` every frame (between NewFrame and Render)
// until it returns false, the window is closed or `stop` is set. Throws
// std::runtime_error when GLFW or OpenGL cannot start.
WindowResult run_window(const std::string& title, int width, int height, const std::function<bool()>& draw,
                        const std::atomic<bool>& stop);

}  // namespace rodcarry::ui
