#pragma once
// The app's and the figures' fonts: DejaVu Sans (Debian's fonts-dejavu-core)
// with the Greek and mathematical glyphs the UI writes (ε, Δ, σ, φ, θ, ±, ≤,
// →, ×, …), at the sizes the UI scales offer. Without the package the ImGui
// default font is used and those glyphs show as '?'.
#include <imgui.h>

#include <string>

namespace rodcarry::ui {

// The scales the app offers (View › UI scale), and the font of each.
constexpr float kUiScales[] = {1.0f, 1.25f, 1.5f, 2.0f};
constexpr int kUiScaleCount = 4;

// Adds the fonts to the current context's atlas (before its first frame).
// Returns false when the font file is missing.
bool add_fonts(ImGuiIO& io);
// The font for a scale index (the default font when fonts were not added).
ImFont* font_for_scale(int index);

// Whether `font` draws every character of the UTF-8 `text` (ImGui draws a
// character it lacks, CJK or emoji with DejaVu Sans, as '?').
bool font_has_glyphs(const ImFont* font, const std::string& text);
// `text`, with a note when the current font lacks some of its characters:
// "名前 (the UI font has no glyph for some characters of this name)".
std::string with_glyph_note(const std::string& text);

}  // namespace rodcarry::ui
