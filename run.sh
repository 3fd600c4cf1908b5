#!/usr/bin/env bash
# The main job: installs what is missing, builds, and evaluates the random
# policy on 1000 seeded starts and on the 9 case-study presets.
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRODCARRY_BUILD_TESTS=OFF >/dev/null
cmake --build build -j"$(nproc)"
./build/app/rodcarry eval --policy random --trials 1000 --seed 1
./build/app/rodcarry eval --policy random --presets assets/presets/cases.toml
