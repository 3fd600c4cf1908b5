#pragma once
// Headless rendering: an OSMesa context (Mesa's software GL, no display) with
// Dear ImGui's OpenGL2 backend (its OpenGL3 loader does not work under OSMesa).
// The same drawing code as the window app renders into an RGBA buffer.
#include <imgui.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/sim/image_size.h"

namespace rodcarry::ui {

// The size parser and its limits live in core (core/sim/image_size.h).
using rodcarry::kMaxImageSide;
using rodcarry::kMinImageSide;
using rodcarry::parse_size;

class OffscreenRenderer {
 public:
  OffscreenRenderer(int width, int height);  // throws std::runtime_error if OSMesa fails
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Draws one ImGui frame with `draw` (called between NewFrame and Render) and
  // returns the pixels, RGBA, top row first.
  // With `read_back` false the pixels are left in the GL buffer (the frame is
  // still drawn and finished), and the returned image is the last one read.
  const std::vector<uint8_t>& render(const std::function<void()>& draw, bool read_back = true);
  // The pixels of the last frame drawn (also when it was drawn without read-back).
  const std::vector<uint8_t>& read_back() {
    image_ = buffer_;
    return image_;
  }
  // Makes this renderer's ImGui context current (to feed it input before render()).
  ImGuiIO& io();
  int width() const { return width_; }
  int height() const { return height_; }
  // The time each frame stands for (ImGui's DeltaTime): 1/60 s unless set.
  void set_frame_time(float seconds) { frame_time_ = seconds; }

 private:
  int width_, height_;
  float frame_time_ = 1.f / 60.f;
  void* context_ = nullptr;  // OSMesaContext
  std::vector<uint8_t> buffer_, image_;
  ImGuiContext* imgui_ = nullptr;
};

// RGBA pixels (top row first) as PNG bytes.
std::string encode_png(int width, int height, const std::vector<uint8_t>& rgba);
// Writes them atomically: InputError if the path is not writable, IoError if
// a write fails (a full disk); the old file is then untouched.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace rodcarry::ui
