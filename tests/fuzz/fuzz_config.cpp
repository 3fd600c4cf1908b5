// A config TOML and --set overrides: parse_config (a --config file) and
// parse_run_config (a run's config.toml, checkpoint's recorded config) on the
// text before the first NUL byte; each line after it is one `--set key=value`
// applied to the parsed config, then validate as the commands do. A config
// that loads must write back (to_toml) as TOML that loads to the same config.
#include <string>

#include "core/sim/config.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input = fuzz::as_text(data, size);
  const size_t nul = input.find('\0');
  const std::string toml = input.substr(0, nul);
  fuzz::expect_clean([&] { parse_run_config(toml, "run.toml"); });
  fuzz::expect_clean([&] {
    Config c = parse_config(toml, "fuzz.toml");
    if (nul != std::string::npos) {
      size_t at = nul + 1;
      while (at <= input.size()) {
        size_t end = input.find('\n', at);
        if (end == std::string::npos) end = input.size();
        apply_override(c, input.substr(at, end - at));
        at = end + 1;
      }
      validate(c);  // as the commands do after their --set list
    }
    const std::string written = to_toml(c);
    try {
      if (to_toml(parse_run_config(written, "written.toml")) != written)
        fuzz::finding("round trip", "to_toml of a loaded config loads to a different config");
    } catch (const InputError& e) {
      fuzz::finding("round trip: to_toml of a loaded config is refused", e.what());
    }
  });
  return 0;
}
