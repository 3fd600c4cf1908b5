#!/usr/bin/env bash
# The main job: installs what is missing, builds, and opens the desktop app on
# the homogeneous learner's default model (assets/models/index.toml) and the
# 9 case presets; also builds the Python module (build/python, docs/python.md).
# With no display it says so and writes the app's screenshots off-screen
# instead (out/screenshots/), and evaluates that model on 1000 seeded starts.
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRODCARRY_BUILD_TESTS=OFF >/dev/null
cmake --build build -j"$(nproc)" --target rodcarry rodcarry_python
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  exec ./build/app/rodcarry gui
fi
echo "run.sh: no display (DISPLAY is not set), so the app cannot open a window;"
echo "run.sh: writing its screenshots off-screen to out/screenshots/ instead."
scripts/screenshots.sh ./build/app/rodcarry out/screenshots
./build/app/rodcarry eval --model assets/models/homogeneous --trials 1000 --seed 7 --starts any
