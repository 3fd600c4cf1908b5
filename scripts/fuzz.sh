#!/usr/bin/env bash
# Coverage-guided fuzzing of rodcarry's parsers (docs/fuzzing.md).
#   scripts/fuzz.sh TARGET MINUTES   fuzz one target that long (TARGET: config, presets, ...)
#   scripts/fuzz.sh --smoke [SECONDS] every target SECONDS (default 20) from its corpus, two
#                                    at a time: the CI run of ./test.sh
#   scripts/fuzz.sh --replay TARGET  every input of its corpus once (no new inputs)
#   scripts/fuzz.sh --merge TARGET   add the hand runs' new inputs that reach new coverage
#                                    to the corpus
#   scripts/fuzz.sh --list           the targets
# Builds build-fuzz (clang-14, libFuzzer, ASan + UBSan) first. New inputs go to
# build-fuzz/work/TARGET/corpus (the smoke's to build-fuzz/smoke/), findings
# to build-fuzz/work/TARGET/findings/; scripts/fuzz.sh --merge TARGET adds the
# new inputs that reach new coverage to tests/fuzz/corpus/TARGET/. A
# finding fails the run and prints the input.
# RODCARRY_FUZZ_NO_BUILD=1 skips the build (a build is running in build-fuzz).
# A target whose tests/fuzz/findings/TARGET/ holds inputs has a known defect
# that is not fixed yet: the smoke only replays its corpus (fuzzing it would
# find the known defect again), and says so.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
build="${RODCARRY_FUZZ_BUILD:-$root/build-fuzz}"
targets=(config presets pose size progress sweep run_json model_json weights trainer_state)

usage() {
  sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

# Per target: its dictionary, the seconds one input may take before it is a
# hang (LibTorch's targets load networks, slower under ASan) and the largest
# input (the corpus's largest file, or 4096 bytes, is libFuzzer's default).
dict_of() {
  case "$1" in
    config | presets | sweep) echo "$root/tests/fuzz/dict/toml.dict" ;;
    model_json | run_json) echo "$root/tests/fuzz/dict/json.dict" ;;
    weights | trainer_state) echo "$root/tests/fuzz/dict/zip.dict" ;;
  esac
}
timeout_of() {
  case "$1" in
    model_json | weights | trainer_state | sweep) echo 10 ;;
    *) echo 5 ;;
  esac
}
max_len_of() {
  case "$1" in
    pose | size) echo 256 ;;
    config | presets | sweep | progress | run_json | model_json) echo 16384 ;;
    *) echo 0 ;;
  esac
}

valid_target() {
  local t
  for t in "${targets[@]}"; do [ "$t" = "$1" ] && return 0; done
  return 1
}

build_targets() {
  [ -n "${RODCARRY_FUZZ_NO_BUILD:-}" ] && return 0  # the binaries are built already
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_COMPILER=clang++-14 \
    "${launcher[@]}" -DRODCARRY_FUZZ=ON -DRODCARRY_BUILD_APP=OFF -DRODCARRY_BUILD_TESTS=OFF \
    >/dev/null
  local names=()
  for t in "$@"; do names+=(--target "fuzz_$t"); done
  cmake --build "$build" -j"$(nproc)" "${names[@]}"
}

known_findings() {  # the known open findings' inputs of a target
  find "$root/tests/fuzz/findings/$1" -type f ! -name '*.md' 2>/dev/null | sort
}

# Prints a finding: the end of the log and the input, bytes shown.
report_finding() {
  local t="$1" log="$2" work="$3"
  echo "FINDING in fuzz_$t (log: $log):"
  grep -v '^#[0-9]' "$log" | tail -40
  local f
  for f in "$work"/findings/*; do
    [ -f "$f" ] || continue
    echo "--- input $f ($(stat -c %s "$f") bytes), the first 1024 shown:"
    head -c 1024 "$f" | od -A d -c | head -40
  done
}

# run TARGET SECONDS [DIR]: fuzzes from the corpus, new inputs and findings in
# DIR/TARGET (build-fuzz/work); 0 when nothing was found.
run() {
  local t="$1" seconds="$2" work="${3:-$build/work}/$1"
  mkdir -p "$work/corpus" "$work/findings"
  rm -f "$work"/findings/*
  local log="$work/fuzz.log" dict opts
  opts=(-max_total_time="$seconds" -timeout="$(timeout_of "$t")" -rss_limit_mb=2560
        -print_final_stats=1 -artifact_prefix="$work/findings/")
  dict="$(dict_of "$t")"
  [ -n "$dict" ] && opts+=(-dict="$dict")
  [ "$(max_len_of "$t")" != 0 ] && opts+=(-max_len="$(max_len_of "$t")")
  # More libFuzzer flags by hand, e.g. RODCARRY_FUZZ_ARGS="-fork=1 -ignore_crashes=1"
  # to go on past a known finding.
  read -r -a extra <<<"${RODCARRY_FUZZ_ARGS:-}"
  opts+=("${extra[@]}")
  if ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0}" UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/tests/fuzz/fuzz_$t" "${opts[@]}" "$work/corpus" "$root/tests/fuzz/corpus/$t" \
    >"$log" 2>&1; then
    echo "fuzz_$t: $seconds s, $(stats "$log")"
  else
    report_finding "$t" "$log" "$work"
    return 1
  fi
}

# replay TARGET [DIR]: each corpus input once.
replay() {
  local t="$1" work="${2:-$build/work}/$1"
  mkdir -p "$work/findings"
  rm -f "$work"/findings/*
  local log="$work/replay.log" inputs
  mapfile -t inputs < <(find "$root/tests/fuzz/corpus/$t" -type f | sort)
  if ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0}" UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/tests/fuzz/fuzz_$t" -timeout="$(timeout_of "$t")" -rss_limit_mb=2560 \
    -artifact_prefix="$work/findings/" "${inputs[@]}" >"$log" 2>&1; then
    echo "fuzz_$t: replayed ${#inputs[@]} corpus inputs"
  else
    report_finding "$t" "$log" "$work"
    return 1
  fi
}

stats() {  # executions and coverage of a libFuzzer log
  local runs cov ft
  runs="$(grep -o 'stat::number_of_executed_units: [0-9]*' "$1" | grep -o '[0-9]*$' || true)"
  cov="$(grep -o 'cov: [0-9]*' "$1" | tail -1 | grep -o '[0-9]*$' || true)"
  ft="$(grep -o 'ft: [0-9]*' "$1" | tail -1 | grep -o '[0-9]*$' || true)"
  echo "${runs:-?} executions, cov ${cov:-?}, ft ${ft:-?}"
}

smoke() {
  local seconds="$1" failed=0 t pids=() names=()
  build_targets "${targets[@]}"
  # Two at a time; each writes its own log, printed in order afterwards. The
  # smoke's inputs and findings are kept apart from the hand runs' (work/).
  local out="$build/smoke"
  mkdir -p "$out"
  for t in "${targets[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n || true; done
    if [ -n "$(known_findings "$t")" ]; then
      (replay "$t" "$out" >"$out/$t.txt" 2>&1; echo $? >"$out/$t.rc") &
    else
      (run "$t" "$seconds" "$out" >"$out/$t.txt" 2>&1; echo $? >"$out/$t.rc") &
    fi
  done
  wait || true
  for t in "${targets[@]}"; do
    cat "$out/$t.txt"
    if [ -n "$(known_findings "$t")" ]; then
      echo "  fuzz_$t: not fuzzed: known open finding(s) in tests/fuzz/findings/$t/ (README.md)"
    fi
    [ "$(cat "$out/$t.rc" 2>/dev/null)" = 0 ] || failed=1
  done
  if [ "$failed" != 0 ]; then
    echo "fuzz smoke: FAILED"
    return 1
  fi
  echo "fuzz smoke: every target clean"
}

[ $# -ge 1 ] || usage
case "$1" in
  --list) printf '%s\n' "${targets[@]}" ;;
  --smoke) smoke "${2:-20}" ;;
  --merge)
    [ $# -eq 2 ] && valid_target "$2" || usage
    build_targets "$2"
    mkdir -p "$build/work/$2/corpus"
    "$build/tests/fuzz/fuzz_$2" -merge=1 -rss_limit_mb=2560 -timeout="$(timeout_of "$2")" \
      "$root/tests/fuzz/corpus/$2" "$build/work/$2/corpus" >"$build/work/$2/merge.log" 2>&1
    tail -1 "$build/work/$2/merge.log"
    ;;
  --replay)
    [ $# -eq 2 ] && valid_target "$2" || usage
    build_targets "$2"
    replay "$2"
    ;;
  *)
    [ $# -eq 2 ] || usage
    valid_target "$1" || { echo "fuzz.sh: unknown target '$1' (scripts/fuzz.sh --list)" >&2; exit 2; }
    [[ "$2" =~ ^[0-9]+$ ]] && [ "$2" -ge 1 ] || { echo "fuzz.sh: MINUTES '$2': expected a whole number >= 1" >&2; exit 2; }
    build_targets "$1"
    run "$1" $(($2 * 60))
    ;;
esac
