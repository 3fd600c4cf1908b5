#include "ui/offscreen.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <backends/imgui_impl_opengl2.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/parse.h"
#include "ui/fonts.h"
#include "ui/wheel_input.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

namespace rodcarry::ui {

OffscreenRenderer::OffscreenRenderer(int width, int height) : width_(width), height_(height) {
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!ctx) throw std::runtime_error("OSMesa could not create a context");
  context_ = ctx;
  buffer_.assign(size_t(width) * height * 4, 0);
  if (!OSMesaMakeCurrent(ctx, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(ctx);
    throw std::runtime_error("OSMesa could not make its context current");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 is the top row, as in a PNG
  IMGUI_CHECKVERSION();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(float(width), float(height));
  // Keys by GLFW's codes, as ImGui's GLFW backend maps them in the window, so
  // that keys fed to io.KeysDown (a test) reach the app as a window's do.
  io.KeyMap[ImGuiKey_LeftArrow] = kKeyLeft;
  io.KeyMap[ImGuiKey_RightArrow] = kKeyRight;
  io.KeyMap[ImGuiKey_UpArrow] = kKeyUp;
  io.KeyMap[ImGuiKey_DownArrow] = kKeyDown;
  io.KeyMap[ImGuiKey_Space] = ' ';  // GLFW_KEY_SPACE
  ImGui::StyleColorsLight();
  add_fonts(io);
  ImGui_ImplOpenGL2_Init();
}

OffscreenRenderer::~OffscreenRenderer() {
  ImGui::SetCurrentContext(imgui_);
  ImGui_ImplOpenGL2_Shutdown();
  ImGui::DestroyContext(imgui_);
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

ImGuiIO& OffscreenRenderer::io() {
  ImGui::SetCurrentContext(imgui_);
  return ImGui::GetIO();
}

const std::vector<uint8_t>& OffscreenRenderer::render(const std::function<void()>& draw,
                                                      bool read_back) {
  ImGui::SetCurrentContext(imgui_);
  OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, width_,
                    height_);
  ImGui_ImplOpenGL2_NewFrame();
  ImGui::GetIO().DeltaTime = frame_time_;
  ImGui::NewFrame();
  draw();
  ImGui::Render();
  glViewport(0, 0, width_, height_);
  const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
  glClearColor(bg.x, bg.y, bg.z, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
  glFinish();
  // OSMesa with Y_UP = 0 writes row 0 at the top of the buffer.
  if (read_back) image_ = buffer_;
  return image_;
}

std::string encode_png(int width, int height, const std::vector<uint8_t>& rgba) {
  std::string bytes;
  auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, width, height, 4, rgba.data(), width * 4))
    throw std::runtime_error("could not encode a " + std::to_string(width) + "x" +
                             std::to_string(height) + " PNG");
  return bytes;
}

void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
  // Encoded in memory, then written like every other file: a unique
  // temporary name, checked writes, fsync, rename (core/sim/files.h).
  write_file_atomically(path, encode_png(width, height, rgba));
}

}  // namespace rodcarry::ui
