#!/usr/bin/env bash
# The test job: installs what is missing, checks the formatting, builds, runs the whole suite, then
# builds and runs the core tests again under AddressSanitizer + UBSan, and the
# threading tests (the session, the worker) under ThreadSanitizer, and runs each
# parser's fuzz target for 20 s (docs/fuzzing.md).
set -euo pipefail
cd "$(dirname "$0")"
# Each phase's end is logged with the seconds since the start (where CI time goes).
phase() { echo "test.sh: $1 done at ${SECONDS} s"; }
scripts/install-deps.sh
phase "install"
# Every C++ file is formatted as .clang-format says (Debian's clang-format).
find app core ui tests python \( -name '*.cpp' -o -name '*.h' \) -print0 | xargs -0 clang-format --dry-run --Werror
jobs="$(nproc)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
phase "build"
(cd build && ctest --output-on-failure -j"$jobs")
phase "tests"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRODCARRY_SANITIZE="address;undefined" \
  -DRODCARRY_BUILD_APP=OFF -DRODCARRY_WITH_TORCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
phase "ASan/UBSan build"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j"$jobs")
phase "ASan/UBSan tests"
# ThreadSanitizer: the learner thread, its snapshots and commands, and the
# worker thread (tests/CMakeLists.txt, rodcarry_thread_tests). LibTorch is not
# instrumented; it only ever runs on the worker thread here.
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRODCARRY_SANITIZE=thread -DRODCARRY_BUILD_APP=OFF >/dev/null
cmake --build build-tsan -j"$jobs" --target rodcarry_thread_tests
phase "TSan build"
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" ./build-tsan/tests/rodcarry_thread_tests
phase "TSan tests"
# Fuzz smoke (docs/fuzzing.md): each parser's libFuzzer target (clang, ASan +
# UBSan, build-fuzz) for 20 s from its corpus, two at a time; a finding fails
# the run and prints the input.
scripts/fuzz.sh --smoke 20
phase "fuzz smoke"
