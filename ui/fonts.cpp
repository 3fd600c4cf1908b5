#include "ui/fonts.h"

#include <imgui_internal.h>
#include <sys/stat.h>

namespace rodcarry::ui {

namespace {
constexpr const char* kFontFile = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
constexpr float kBaseSize = 15.0f;

const ImWchar* glyph_ranges() {
  static const ImWchar ranges[] = {
      0x0020, 0x00FF,  // Basic Latin, Latin-1 (±, ×, °, ²)
      0x0370, 0x03FF,  // Greek (ε, Δ, σ, φ, θ, τ, γ)
      0x2010, 0x2027,  // dashes, quotes, bullets, … (– — ‘ ’ “ ” • …)
      0x2070, 0x209F,  // super- and subscripts
      0x2190, 0x21FF,  // arrows (→ ↑)
      0x2200, 0x22FF,  // mathematical operators (− ≤ ≥ ≈ ∈ √ Σ)
      0x25A0, 0x25FF,  // geometric shapes (■ ▲ ●)
      0,
  };
  return ranges;
}
}  // namespace

bool add_fonts(ImGuiIO& io) {
  struct stat st;
  if (stat(kFontFile, &st) != 0) return false;
  ImFontConfig cfg;
  cfg.OversampleH = 2;
  cfg.OversampleV = 1;
  for (int i = 0; i < kUiScaleCount; ++i)
    if (!io.Fonts->AddFontFromFileTTF(kFontFile, kBaseSize * kUiScales[i], &cfg, glyph_ranges()))
      return false;
  io.FontDefault = io.Fonts->Fonts[0];
  return true;
}

ImFont* font_for_scale(int index) {
  ImGuiIO& io = ImGui::GetIO();
  if (io.Fonts->Fonts.Size < kUiScaleCount)
    return io.Fonts->Fonts.empty() ? nullptr : io.Fonts->Fonts[0];
  return io.Fonts->Fonts[index < 0 || index >= kUiScaleCount ? 0 : index];
}

bool font_has_glyphs(const ImFont* font, const std::string& text) {
  if (!font) return true;
  const char* p = text.c_str();
  const char* end = p + text.size();
  while (p < end) {
    unsigned int c = 0;
    const int n = ImTextCharFromUtf8(&c, p, end);
    if (n <= 0) break;
    p += n;
    if (c >= 0x20 && c != 0x7f && !font->FindGlyphNoFallback(ImWchar(c))) return false;
  }
  return true;
}

std::string with_glyph_note(const std::string& text) {
  if (font_has_glyphs(ImGui::GetFont(), text)) return text;
  return text + " (the UI font has no glyph for some characters of this name)";
}

}  // namespace rodcarry::ui
