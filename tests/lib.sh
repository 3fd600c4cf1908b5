# Shared by the shell tests (cli_test.sh, sweep_test.sh, fault_test.sh):
# pass / fail counters, a bounded wait, and the check of a refused command.
# The sourcing script sets $bin (the rodcarry binary) and $tmp (a scratch dir).
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# wait_bounded PID SECONDS: waits for a background process, at most SECONDS;
# kills it (and fails) past that. Returns the process's exit status.
wait_bounded() {
  local pid="$1" limit="$2" i
  for ((i = 0; i < limit * 10; i++)); do
    kill -0 "$pid" 2>/dev/null || { wait "$pid"; return $?; }
    sleep 0.1
  done
  echo "FAIL: process $pid still running after ${limit} s; killed"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 124
}

# wait_until SECONDS COMMAND...: runs COMMAND every 0.1 s until it succeeds
# (returns 0) or SECONDS of real time have passed (returns 1, saying so).
wait_until() {
  local limit="$1"
  shift
  local end=$((SECONDS + limit))
  until "$@"; do
    if [ "$SECONDS" -ge "$end" ]; then echo "waited ${limit} s for: $*"; return 1; fi
    sleep 0.1
  done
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
  local pid="$1" bit=$((1 << (${2:-2} - 1))) i cgt
  for ((i = 0; i < 6000; i++)); do
    cgt=$(awk '/^SigCgt/ { print $2 }' /proc/"$pid"/status 2>/dev/null)
    [ -n "$cgt" ] && [ $((0x$cgt & bit)) != 0 ] && return 0
    sleep 0.01
  done
  return 1
}
