#include "core/sim/image_size.h"

#include "core/sim/error.h"
#include "core/sim/parse.h"

namespace rodcarry {

void parse_size(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  const auto w = x == std::string::npos ? std::nullopt
                                        : parse_integer<int>(std::string_view(text).substr(0, x));
  const auto h = x == std::string::npos ? std::nullopt
                                        : parse_integer<int>(std::string_view(text).substr(x + 1));
  if (!w || !h || *w < kMinImageSide || *h < kMinImageSide || *w > kMaxImageSide ||
      *h > kMaxImageSide)
    throw InputError("--size " + text + ": expected WxH with each side in [" +
                     std::to_string(kMinImageSide) + ", " + std::to_string(kMaxImageSide) +
                     "], for example 1200x900");
  width = *w;
  height = *h;
}

}  // namespace rodcarry
