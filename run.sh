#!/usr/bin/env bash
# The main job: installs what is missing, builds, and evaluates the shipped
# homogeneous model (and, for comparison, the random policy) on 1000 seeded
# starts and on the 9 case-study presets.
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRODCARRY_BUILD_TESTS=OFF >/dev/null
cmake --build build -j"$(nproc)" --target rodcarry
./build/app/rodcarry eval --model assets/models/homogeneous --trials 1000 --seed 7
./build/app/rodcarry eval --model assets/models/homogeneous --presets assets/presets/cases.toml
./build/app/rodcarry eval --policy random --trials 1000 --seed 7
