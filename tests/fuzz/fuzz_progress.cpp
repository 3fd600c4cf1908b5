// A run's progress.csv (resume, the app's plots, reports, sweeps' curves).
#include "core/sim/progress.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::expect_clean([&] {
    const auto rows = parse_progress(fuzz::as_text(data, size), "progress.csv");
    windowed_success(rows);
  });
  return 0;
}
