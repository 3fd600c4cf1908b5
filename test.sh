#!/usr/bin/env bash
# The test job: installs what is missing, builds, runs the whole suite, then
# builds and runs the core tests again under AddressSanitizer + UBSan.
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps.sh
jobs="$(nproc)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
(cd build && ctest --output-on-failure -j"$jobs")
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRODCARRY_SANITIZE="address;undefined" \
  -DRODCARRY_BUILD_APP=OFF -DRODCARRY_WITH_TORCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j"$jobs")
