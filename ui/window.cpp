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

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace rodcarry::ui {

namespace {
// Dear ImGui 1.86 keeps only the current up/down state of each key
// (io.KeysDown): a key pressed and released within one glfwPollEvents (a quick
// tap, or any tap when frames are slow) is never seen down, so Ctrl+Q could be
// lost. Between ImGui's GLFW callback and GLFW sits this filter: a release of
// a key pressed since the last frame is held back until that frame has run.
struct KeyTaps {
  GLFWkeyfun imgui = nullptr;  // the backend's callback
  std::vector<int> pressed;    // keys pressed since the last frame
  struct Release {
    int key, scancode, mods;
  };
  std::vector<Release> held;   // their releases, for after the frame

  static void on_key(GLFWwindow* window, int key, int scancode, int action, int mods) {
    auto* self = static_cast<KeyTaps*>(glfwGetWindowUserPointer(window));
    if (action == GLFW_PRESS) self->pressed.push_back(key);
    if (action == GLFW_RELEASE)
      for (int k : self->pressed)
        if (k == key) {
          self->held.push_back({key, scancode, mods});
          return;
        }
    if (self->imgui) self->imgui(window, key, scancode, action, mods);
  }
  // After a frame: what was pressed has been seen; let the held releases through.
  void after_frame(GLFWwindow* window) {
    pressed.clear();
    std::vector<Release> now;
    now.swap(held);
    for (const Release& r : now)
      if (imgui) imgui(window, r.key, r.scancode, GLFW_RELEASE, r.mods);
  }
};
}  // namespace

bool display_available() {
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (d && *d) || (w && *w);
}

WindowResult run_window(const std::string& title, int width, int height, const std::function<bool()>& draw,
                        const std::atomic<bool>& stop) {
  if (!glfwInit()) throw std::runtime_error("GLFW could not start (no usable display?)");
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
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  KeyTaps taps;
  glfwSetWindowUserPointer(window, &taps);
  taps.imgui = glfwSetKeyCallback(window, &KeyTaps::on_key);
  if (!ImGui_ImplOpenGL3_Init("#version 150")) {
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext(ctx);
    glfwDestroyWindow(window);
    glfwTerminate();
    throw std::runtime_error("the OpenGL3 backend could not start");
  }
  WindowResult result;
  const auto t0 = std::chrono::steady_clock::now();
  bool go = true;
  while (go && !glfwWindowShouldClose(window) && !stop.load()) {
    glfwPollEvents();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    go = draw();
    ImGui::Render();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    glViewport(0, 0, w, h);
    const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    glClearColor(bg.x, bg.y, bg.z, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glfwSwapBuffers(window);
    taps.after_frame(window);
    ++result.frames;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  glfwSetKeyCallback(window, taps.imgui);  // the backend restores what it replaced
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext(ctx);
  glfwDestroyWindow(window);
  glfwTerminate();
  return result;
}

}  // namespace rodcarry::ui
