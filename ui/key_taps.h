// Key events between GLFW and Dear ImGui 1.86 (used by ui/window.cpp).
#pragma once

#include <functional>
#include <vector>

namespace rodcarry::ui {

// Dear ImGui 1.86 keeps only the current up/down state of each key
// (io.KeysDown): a key pressed and released within one glfwPollEvents (a quick
// tap, or any tap when frames are slow) is never seen down, so Ctrl+Q could be
// lost. This filter sits between GLFW and ImGui's callback: once a key has
// gone down since the last frame, every release (of any key) is held back
// until that frame has run, and every event after a held one waits behind it,
// in order. xdotool's Ctrl+Q arrives as Ctrl down, Q down, Ctrl up, Q up:
// with Ctrl down in one poll and the rest in the next, holding only Q's own
// release gave the frame Q down with Ctrl already up.
class KeyTaps {
 public:
  static constexpr int kRelease = 0, kPress = 1;  // GLFW_RELEASE, GLFW_PRESS (window.cpp checks)
  struct Event {
    int key, scancode, action, mods;
  };
  explicit KeyTaps(std::function<void(const Event&)> to_imgui) : to_imgui_(std::move(to_imgui)) {}

  // An event from GLFW: passed on now, or held for after the frame.
  void feed(const Event& e) {
    if (!held_.empty()) {  // behind a held event: keep the order
      held_.push_back(e);
      return;
    }
    if (e.action == kPress) pressed_since_frame_ = true;
    if (e.action == kRelease && pressed_since_frame_) {
      held_.push_back(e);
      return;
    }
    to_imgui_(e);
  }
  // After a frame: what went down has been seen; the held events go on
  // through the filter (a tap among them is held for the next frame).
  void after_frame() {
    pressed_since_frame_ = false;
    std::vector<Event> now;
    now.swap(held_);
    for (const Event& e : now) feed(e);
  }

 private:
  std::function<void(const Event&)> to_imgui_;
  bool pressed_since_frame_ = false;
  std::vector<Event> held_;
};

}  // namespace rodcarry::ui
