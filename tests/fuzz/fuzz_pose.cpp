// A --pose string: "x,y,phi[,th1,th2]", angles in radians or with "deg".
#include "core/sim/presets.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::expect_clean([&] { parse_pose(fuzz::as_text(data, size)); });
  return 0;
}
