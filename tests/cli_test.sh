#!/usr/bin/env bash
# The command line as a user runs it: exit codes, one-line messages that name
# the bad value, and JSON that adds up. Usage: cli_test.sh path/to/rodcarry
set -u
bin="$1"
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect_error STATUS PATTERN ARGS...: exit STATUS, one stderr line matching PATTERN.
expect_error() {
  local want="$1" pattern="$2"
  shift 2
  "$bin" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
  local got=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  if [ "$got" != "$want" ]; then bad "$* exited $got, want $want: $(cat "$tmp/err")"; return; fi
  if [ "$lines" != 1 ]; then bad "$* printed $lines stderr lines: $(cat "$tmp/err")"; return; fi
  if ! grep -q -- "$pattern" "$tmp/err"; then bad "$*: '$(cat "$tmp/err")' lacks '$pattern'"; return; fi
  ok
}

expect_error 2 "trials" eval --policy random --trials -5
expect_error 2 "abc" eval --policy random --trials abc
expect_error 2 "--frobnicate" eval --policy random --frobnicate
expect_error 2 "robot 2.*west wall" eval --policy random --pose -4.0,0,0
expect_error 2 "robot 1.*overlaps the east wall" eval --policy random --pose 4.9,0,1.5707963
expect_error 2 "not a number" eval --policy random --pose 1,zz,0
expect_error 2 "--policy" eval --trials 3
expect_error 2 "greedy" eval --policy greedy
expect_error 2 "unknown key 'task.nope'" eval --policy random --set task.nope=1
expect_error 2 "task.horizon" eval --policy random --set task.horizon=-1
expect_error 2 "no such file" eval --policy random --presets "$tmp/none.toml"
printf '[[case]]\nname = "ok"\nx = 0.0\ny = 0.0\nphi = 0.0\n[[case]]\nname = "in the wall"\nx = 4.5\ny = 0.0\nphi = 0.0\n' >"$tmp/broken.toml"
expect_error 2 "broken.toml: entry 2 ('in the wall')" eval --policy random --presets "$tmp/broken.toml"
printf '[task]\nhorizon = "long"\n' >"$tmp/cfg.toml"
expect_error 2 "task.horizon" eval --policy random --config "$tmp/cfg.toml"
expect_error 2 "env" bench physics

# A good run: JSON whose outcomes add up to the trials.
if out=$("$bin" eval --policy random --trials 50 --seed 1 --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); o=j["outcomes"]; assert j["trials"]==50 and o["success"]+o["wall"]+o["timeout"]==50 and j["seed"]==1' "$out"; then
  ok
else
  bad "eval --json: $out"
fi
if out=$("$bin" eval --policy random --presets "$root/assets/presets/cases.toml" --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["trials"]==9 and len(j["cases"])==9' "$out"; then
  ok
else
  bad "eval --presets --json: $out"
fi
if out=$("$bin" eval --policy random --pose 0,0,0 --json) &&
   python3 -c 'import json,sys; assert json.loads(sys.argv[1])["trials"]==1' "$out"; then ok; else bad "eval --pose: $out"; fi
if out=$("$bin" bench env --seconds 0.3 --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["env_steps_per_s"]>0 and j["substeps_per_env_step"]==10' "$out"; then
  ok
else
  bad "bench env --json: $out"
fi
# The config the tool prints loads back as it is.
"$bin" config >"$tmp/resolved.toml" && "$bin" config --config "$tmp/resolved.toml" | cmp -s - "$tmp/resolved.toml" && ok || bad "config round trip"
"$bin" config --reference | cmp -s - <(sed -n '/^| key/,/^$/p' "$root/docs/config.md" | sed '/^$/d') && ok || bad "docs/config.md is out of date: regenerate with rodcarry config --reference"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
