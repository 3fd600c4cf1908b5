# Shared by the shell tests (cli_test.sh, sweep_test.sh, fault_test.sh, gui_smoke.sh):
# pass / fail counters, waits on a condition against a real deadline, and the check of a refused command.
# The sourcing script sets $bin (the rodcarry binary) and $tmp (a scratch dir).
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# wait_bounded PID SECONDS: waits for a background process, at most SECONDS
# of real time; kills it (and fails) past that. Returns its exit status.
wait_bounded() {
  local pid="$1" limit="$2"
  local end=$((SECONDS + limit + 1)) # $SECONDS is whole seconds: + 1 waits at least the limit
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$SECONDS" -ge "$end" ]; then
      echo "FAIL: process $pid still running after ${limit} s; killed"
      kill -9 "$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      return 124
    fi
    sleep 0.1
  done
  wait "$pid"
}

# wait_until [--every S] SECONDS COMMAND...: runs COMMAND every S seconds
# (0.1 when left out) until it succeeds (returns 0) or SECONDS of real time
# have passed (returns 1, saying so).
wait_until() {
  local every=0.1
  if [ "$1" = --every ]; then every="$2"; shift 2; fi
  local limit="$1"
  shift
  local end=$((SECONDS + limit + 1)) # $SECONDS is whole seconds: + 1 waits at least the limit
  until "$@"; do
    if [ "$SECONDS" -ge "$end" ]; then echo "waited ${limit} s for: $*"; return 1; fi
    sleep "$every"
  done
}

# lines_at_least FILE N: FILE exists and has at least N lines (for wait_until).
lines_at_least() { [ -f "$1" ] && [ "$(wc -l <"$1")" -ge "$2" ]; }

# has_handler PID BIT: the process has a handler installed for the signal
# whose SigCgt bit is BIT (for wait_until).
has_handler() {
  local cgt
  cgt=$(awk '/^SigCgt/ { print $2 }' /proc/"$1"/status 2>/dev/null)
  [ -n "$cgt" ] && [ $((0x$cgt & $2)) != 0 ]
}

# expect_error STATUS PATTERN ARGS...: rodcarry ARGS exits STATUS within two
# minutes with exactly one stderr line matching PATTERN.
expect_error() {
  local want="$1" pattern="$2"
  shift 2
  timeout 120 "$bin" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
  local got=$?
  local cmd="$*"
  cmd="${cmd:0:200}"
  if [ "$got" != "$want" ]; then bad "$cmd exited $got, want $want: $(head -c 400 "$tmp/err")"; return; fi
  if [ "$(wc -l <"$tmp/err")" != 1 ]; then bad "$cmd printed $(wc -l <"$tmp/err") stderr lines: $(head -c 400 "$tmp/err")"; return; fi
  grep -q -- "$pattern" "$tmp/err" && ok || bad "$cmd: '$(head -c 300 "$tmp/err")' lacks '$pattern'"
}

# wait_handler PID [SIGNAL]: waits (up to 60 s) until the process has installed
# its handler of SIGNAL (a number; 2, SIGINT, when left out: SigCgt in /proc),
# so that a signal sent next is its own to take.
wait_handler() {
  wait_until --every 0.01 60 has_handler "$1" $((1 << (${2:-2} - 1)))
}
