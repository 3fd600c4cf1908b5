// A presets file (--presets, assets/presets/cases.toml): load_presets reads
// it from a path, so the input is written to a file on tmpfs first.
#include "core/sim/presets.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = fuzz::scratch() + "/cases.toml";
  fuzz::write_bytes(path, {reinterpret_cast<const char*>(data), size});
  fuzz::expect_clean([&] { load_presets(path, TaskConfig{}); });
  return 0;
}
