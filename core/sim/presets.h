#pragma once
// Named initial conditions (docs/design.md §7): a TOML file with a [[case]] array, each
// entry `name`, `x`, `y`, `phi` and optionally `theta1`, `theta2` (radians;
// the headings default to perpendicular to the rod, both facing phi + π/2).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/geometry.h"

namespace rodcarry {

struct Preset {
  std::string name;
  InitialCondition start;
};

// Loads and validates every entry; throws InputError naming the file and the
// entry (1-based) for a malformed or invalid one.
std::vector<Preset> load_presets(const std::string& path, const TaskConfig& task);

// The largest presets file load_presets reads.
constexpr int64_t kMaxPresetsBytes = int64_t(16) << 20;

// Writes presets atomically (temporary file, then rename): as many as fit in
// kMaxPresetsBytes, in order, so that the file always loads again. Returns
// how many it wrote.
size_t save_presets(const std::string& path, const std::vector<Preset>& presets);

// A preset name as a terminal may show it: control characters (C0, DEL and
// C1, which move the cursor, ring, or set colours) escaped as \xNN or \u{NN}.
std::string printable_name(const std::string& name);

// Parses "x,y,phi[,th1,th2]" (the --pose form): x, y in metres, the angles in
// radians or, with a "deg" suffix ("90deg"), degrees; throws InputError.
InitialCondition parse_pose(const std::string& text);

}  // namespace rodcarry
