#pragma once
// The "WxH" image size of `rodcarry render --size` and `gui --headless --size`.
#include <string>

namespace rodcarry {

// Sizes `rodcarry render` and `gui --headless` accept.
constexpr int kMinImageSide = 64, kMaxImageSide = 8192;
// Parses "WxH"; throws InputError naming the value and the accepted range.
void parse_size(const std::string& text, int& width, int& height);

}  // namespace rodcarry
