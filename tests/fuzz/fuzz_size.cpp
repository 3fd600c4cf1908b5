// A --size string "WxH" (render, gui --headless). An accepted size must lie
// within the documented limits.
#include "core/sim/image_size.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::expect_clean([&] {
    int w = 0, h = 0;
    parse_size(fuzz::as_text(data, size), w, h);
    if (w < kMinImageSide || h < kMinImageSide || w > kMaxImageSide || h > kMaxImageSide)
      fuzz::finding("size", "an accepted size is outside the limits");
  });
  return 0;
}
