#include "ui/window.h"

// GL calls go through the OpenGL3 backend's own loader (resolved from the
// window's libGL at run time), never through the OSMesa symbols the headless
// renderer links.
#include <backends/imgui_impl_opengl3_loader.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "ui/fonts.h"
#include "ui/key_taps.h"

namespace rodcarry::ui {

namespace {
static_assert(KeyTaps::kRelease == GLFW_RELEASE && KeyTaps::kPress == GLFW_PRESS);
// ui/wheel_input.h mirrors GLFW's codes.
static_assert(kKeyRight == GLFW_KEY_RIGHT && kKeyLeft == GLFW_KEY_LEFT &&
              kKeyDown == GLFW_KEY_DOWN && kKeyUp == GLFW_KEY_UP && kKeyW == GLFW_KEY_W &&
              kKeyA == GLFW_KEY_A && kKeyS == GLFW_KEY_S && kKeyD == GLFW_KEY_D);
static_assert(kPadLeftX == GLFW_GAMEPAD_AXIS_LEFT_X && kPadLeftY == GLFW_GAMEPAD_AXIS_LEFT_Y &&
              kPadDpadUp == GLFW_GAMEPAD_BUTTON_DPAD_UP &&
              kPadDpadRight == GLFW_GAMEPAD_BUTTON_DPAD_RIGHT &&
              kPadDpadDown == GLFW_GAMEPAD_BUTTON_DPAD_DOWN &&
              kPadDpadLeft == GLFW_GAMEPAD_BUTTON_DPAD_LEFT);
static_assert(sizeof(GLFWgamepadstate::axes) == sizeof(float) * 6 &&
              sizeof(GLFWgamepadstate::buttons) == 15);

// The first joystick with a gamepad mapping, if one is connected.
std::optional<GamepadState> first_gamepad() {
  for (int jid = GLFW_JOYSTICK_1; jid <= GLFW_JOYSTICK_LAST; ++jid) {
    GLFWgamepadstate st;
    if (!glfwJoystickIsGamepad(jid) || !glfwGetGamepadState(jid, &st)) continue;
    GamepadState g;
    std::copy(std::begin(st.axes), std::end(st.axes), g.axes.begin());
    std::copy(std::begin(st.buttons), std::end(st.buttons), g.buttons.begin());
    return g;
  }
  return std::nullopt;
}
// The input filters of each window (GLFW's user pointer) and what they pass to.
struct WindowInput {
  GLFWwindow* window = nullptr;
  GLFWkeyfun imgui = nullptr;  // the backend's callback
  KeyTaps taps{[this](const KeyTaps::Event& e) {
    if (imgui) imgui(window, e.key, e.scancode, e.action, e.mods);
  }};
  // Any key, motion, button or scroll since the last frame (a calm window's
  // wait ends on it).
  bool input = false;
  static void on_key(GLFWwindow* window, int key, int scancode, int action, int mods) {
    auto* self = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    self->input = true;
    self->taps.feed({key, scancode, action, mods});
  }
  GLFWscrollfun imgui_scroll = nullptr;
  static void on_scroll(GLFWwindow* window, double dx, double dy) {
    auto* self = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    self->input = true;
    if (self->imgui_scroll) self->imgui_scroll(window, dx, dy);
  }
  // Where the mouse was when a button went down. The backend reads the
  // cursor once a frame, so a press and a move seen in one poll would land
  // where the move ended (a quick drag then misses the robot it began on):
  // the frame of the press sees the mouse where the press was.
  GLFWcursorposfun imgui_cursor = nullptr;
  GLFWmousebuttonfun imgui_button = nullptr;
  ImVec2 cursor{-FLT_MAX, -FLT_MAX};  // the last motion event's position
  std::optional<ImVec2> pressed_at;
  static void on_cursor(GLFWwindow* window, double x, double y) {
    auto* self = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    self->cursor = ImVec2(float(x), float(y));
    self->input = true;
    if (self->imgui_cursor) self->imgui_cursor(window, x, y);
  }
  static void on_button(GLFWwindow* window, int button, int action, int mods) {
    auto* self = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    self->input = true;
    if (action == GLFW_PRESS && !self->pressed_at && self->cursor.x > -FLT_MAX)
      self->pressed_at = self->cursor;
    if (self->imgui_button) self->imgui_button(window, button, action, mods);
  }
};
}  // namespace

bool display_available() {
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (d && *d) || (w && *w);
}

void fit_window(int& width, int& height, int work_w, int work_h, float ui_scale) {
  if (width > 0 && height > 0) return;
  const float s = std::max(1.f, ui_scale);
  width = int(std::lround(1280 * s)), height = int(std::lround(800 * s));
  if (work_w <= 0 || work_h <= 0) return;
  // Leave room for the window's own title bar and frame.
  const int max_w = work_w - 16, max_h = work_h - 48;
  width = std::max(640, std::min(width, max_w));
  height = std::max(480, std::min(height, max_h));
}

namespace {
void on_glfw_error(int code, const char* text) {
  std::fprintf(stderr, "rodcarry: GLFW error %d: %s\n", code, text);
}
}  // namespace

double frame_period(bool focused, bool iconified, bool wants_pixels, bool calm) {
  if (wants_pixels) return 1.0 / 60;
  if (iconified) return 1.0 / 4;
  if (calm) return 1.0 / kCalmFps;
  return focused ? 1.0 / 60 : 1.0 / 15;
}

WindowResult run_window(const std::string& title, int width, int height,
                        const std::function<bool(WindowFrame&)>& draw,
                        const std::atomic<bool>& stop, float ui_scale) {
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) throw std::runtime_error("GLFW could not start (no usable display?)");
  {
    int wx = 0, wy = 0, ww = 0, wh = 0;
    if (GLFWmonitor* m = glfwGetPrimaryMonitor()) glfwGetMonitorWorkarea(m, &wx, &wy, &ww, &wh);
    fit_window(width, height, ww, wh, ui_scale);
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 2);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GL_TRUE);
  GLFWwindow* window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    throw std::runtime_error("GLFW could not open an OpenGL 3.2 window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  IMGUI_CHECKVERSION();
  ImGuiContext* ctx = ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsLight();
  add_fonts(ImGui::GetIO());
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  WindowInput keys;
  keys.window = window;
  glfwSetWindowUserPointer(window, &keys);
  keys.imgui = glfwSetKeyCallback(window, &WindowInput::on_key);
  keys.imgui_cursor = glfwSetCursorPosCallback(window, &WindowInput::on_cursor);
  keys.imgui_button = glfwSetMouseButtonCallback(window, &WindowInput::on_button);
  keys.imgui_scroll = glfwSetScrollCallback(window, &WindowInput::on_scroll);
  if (!ImGui_ImplOpenGL3_Init("#version 150")) {
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext(ctx);
    glfwDestroyWindow(window);
    glfwTerminate();
    throw std::runtime_error("the OpenGL3 backend could not start");
  }
  WindowResult result;
  const auto t0 = std::chrono::steady_clock::now();
  // At most 60 frames a second: where the display does not hold the swap to
  // its refresh (Xvfb, some drivers), an uncapped loop would draw 100 or more
  // and take CPU from the learner on a small machine. Fewer when nobody
  // watches (frame_period).
  const auto tick = std::chrono::microseconds(16667);
  auto next_frame = t0;
  bool go = true;
  while (go && !glfwWindowShouldClose(window) && !stop.load()) {
    glfwPollEvents();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (keys.pressed_at && ImGui::GetIO().MousePos.x > -FLT_MAX)
      ImGui::GetIO().MousePos = *keys.pressed_at;
    keys.pressed_at.reset();
    ImGui::NewFrame();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    WindowFrame frame;
    frame.width = w;
    frame.height = h;
    frame.gamepad = first_gamepad();
    go = draw(frame);
    ImGui::Render();
    glViewport(0, 0, w, h);
    const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    glClearColor(bg.x, bg.y, bg.z, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (frame.on_pixels) {
      // The back buffer, bottom row first in GL: flip to top row first.
      std::vector<uint8_t> raw(size_t(w) * h * 4), rgba(raw.size());
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
      for (int y = 0; y < h; ++y)
        std::copy_n(raw.begin() + size_t(h - 1 - y) * w * 4, size_t(w) * 4,
                    rgba.begin() + size_t(y) * w * 4);
      frame.on_pixels(rgba, w, h);
    }
    glfwSwapBuffers(window);
    keys.taps.after_frame();
    ++result.frames;
    const bool focused = glfwGetWindowAttrib(window, GLFW_FOCUSED) != 0,
               iconified = glfwGetWindowAttrib(window, GLFW_ICONIFIED) != 0;
    const double period = frame_period(focused, iconified, bool(frame.on_pixels), frame.calm);
    const bool watched = focused && !iconified;
    keys.input = false;
    next_frame += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(period));
    auto now = std::chrono::steady_clock::now();
    if (next_frame <= now) next_frame = now;  // behind: no burst to catch up
    // A long wait is taken a tick at a time, events polled between: a window
    // that regains the focus (or is shown again) draws at once.
    while (now < next_frame) {
      std::this_thread::sleep_until(std::min(next_frame, now + tick));
      now = std::chrono::steady_clock::now();
      if (period <= 1.0 / 60 || now >= next_frame) break;
      glfwPollEvents();
      // An input draws at once, and so does the focus back (or the window
      // shown again) after it was away.
      const bool back = keys.input || (!watched && glfwGetWindowAttrib(window, GLFW_FOCUSED) &&
                                       !glfwGetWindowAttrib(window, GLFW_ICONIFIED));
      if (back) {
        next_frame = now;
        break;
      }
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The backend restores what it replaced.
  glfwSetKeyCallback(window, keys.imgui);
  glfwSetCursorPosCallback(window, keys.imgui_cursor);
  glfwSetMouseButtonCallback(window, keys.imgui_button);
  glfwSetScrollCallback(window, keys.imgui_scroll);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext(ctx);
  glfwDestroyWindow(window);
  glfwTerminate();
  return result;
}

}  // namespace rodcarry::ui
