#pragma once
// Named initial conditions (docs/design.md §7): a TOML file with a [[case]] array, each
// entry `name`, `x`, `y`, `phi` and optionally `theta1`, `theta2` (radians;
// the headings default to perpendicular to the rod, both facing phi + π/2).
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

// Writes presets atomically (temporary file, then rename).
void save_presets(const std::string& path, const std::vector<Preset>& presets);

// Parses "x,y,phi[,th1,th2]" (the --pose form): x, y in metres, the angles in
// radians or, with a "deg" suffix ("90deg"), degrees; throws InputError.
InitialCondition parse_pose(const std::string& text);

}  // namespace rodcarry
