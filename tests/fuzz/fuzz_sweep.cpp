// A sweep file (rodcarry sweep FILE): parse_sweep as load_sweep calls it,
// with the file's directory holding a base config "base.toml" it may name;
// then the job list and each job's config, as the command makes them.
#include "core/learn/sweep.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::write_bytes(fuzz::scratch() + "/base.toml", to_toml(Config{}));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::expect_clean([&] {
    const SweepSpec spec =
        parse_sweep(fuzz::as_text(data, size), fuzz::scratch() + "/sweep.toml", fuzz::scratch());
    sweep_toml(spec);
    for (const auto& job : sweep_jobs(spec)) job_config(spec, job);
  });
  return 0;
}
