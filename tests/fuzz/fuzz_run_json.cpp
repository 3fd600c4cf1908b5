// A run directory's run.json (resume of a run without an intact checkpoint,
// train --force): recorded_run_seed reads its seed.
#include "core/learn/run.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = fuzz::scratch();
  fuzz::write_bytes(dir + "/run.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expect_clean([&] { recorded_run_seed(dir); });
  return 0;
}
