// A run directory's run.json (what marks a folder as a run, its seed and
// algorithm): read_run_record (core/sim/run_dir.h) reads it.
#include "core/sim/run_dir.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = fuzz::scratch();
  fuzz::write_bytes(dir + "/run.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expect_clean([&] { read_run_record(dir); });
  return 0;
}
