#!/bin/bash
# The real window under Xvfb: GLFW + OpenGL3, training running, a mouse click
# on "Pause" and Ctrl+Q to close; the learner must stop and save the run.
# usage: gui_smoke.sh path/to/rodcarry
set -u
bin=$(readlink -f "$1")
for t in xvfb-run xdotool; do command -v $t > /dev/null || { echo "FAIL: $t is not installed"; exit 1; }; done
lib="$(readlink -f "$(dirname "$0")")/lib.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# on_screen WxH LOG CLEAN SCRIPT: runs SCRIPT (bash, with $1 the binary, $2
# the scratch folder, $3 lib.sh) under a new Xvfb of that size, up to three
# times. Each server gets a display number this test has not used yet:
# xvfb-run -a would take the number of the server it just killed, and that
# one is not always gone (its socket still bound) when the next one starts,
# so the app's connection reaches the dying server ("Failed to open display").
# If LOG says so anyway, or SCRIPT never ran (LOG missing: the server did not
# start), the files named by CLEAN are removed and SCRIPT runs again; the
# server's own words are in xvfb.err.
display=99
on_screen() {
  local size=$1 log=$2 clean=$3 script=$4 attempt
  for attempt in 1 2 3; do
    display=$((display + 1))
    while [ -e /tmp/.X$display-lock ] || [ -e /tmp/.X11-unix/X$display ]; do display=$((display + 1)); done
    : > "$tmp/xvfb.err"  # xvfb-run appends: this server's words only
    xvfb-run -n $display -e "$tmp/xvfb.err" -s "-screen 0 ${size}x24" \
      bash -c "$script" _ "$bin" "$tmp" "$lib"
    [ -f "$log" ] && ! grep -q "Failed to open display" "$log" && return 0
    echo "(attempt $attempt on ${size}, display :$display: the app did not reach the test's display)" >&2
    cat "$tmp/xvfb.err" >&2
    [ $attempt = 3 ] || (cd "$tmp" && rm -rf $clean)
  done
  return 1
}
on_screen 1400x900 "$tmp/out.txt" "run out.txt" '
  bin=$1; tmp=$2; . "$3"
  "$bin" gui --train homogeneous --out "$tmp/run" --size 1280x800 > "$tmp/out.txt" 2>&1 &
  pid=$!
  # The window, or the app gone (a display it could not open): no wait for nothing.
  window() {
    win=$(xdotool search --name "^rodcarry$" 2>/dev/null | head -1)
    [ -n "$win" ] || ! kill -0 $pid 2> /dev/null
  }
  win=""
  wait_until 30 window  # a cold start under load (libtorch from disk) is slow
  if [ -z "$win" ]; then echo "FAIL: no window appeared"; kill $pid 2> /dev/null; cat "$tmp/out.txt"; exit 1; fi
  # Training is under way (episodes logged) before the click, up to 60 s.
  wait_until 60 lines_at_least "$tmp/run/progress.csv" 2
  # The click on Pause: the window may be mapped before its first frame is
  # drawn (training can log its first episodes sooner), and a click before
  # that frame is lost; so it is sent again, up to three times, while the
  # learner goes on logging episodes. The click has been taken once two
  # reads of progress.csv a second apart agree.
  for try in 1 2 3; do
    xdotool mousemove --window "$win" 1020 134 click 1  # the Pause button of the Training panel (after Stop, as wide as "Start training")
    rows=-1 paused=0
    for i in $(seq 6); do
      now=$(wc -l < "$tmp/run/progress.csv")
      [ "$now" = "$rows" ] && { paused=1; break; }
      rows=$now
      sleep 1  # reads a second apart: the interval is the measure, not a wait
    done
    [ $paused = 1 ] && break
    echo "(click on Pause try $try: still training)" >&2
  done
  # Ctrl+Q, to the focused window; under a loaded machine a keystroke can be
  # lost between xdotool and the X server, so it is sent up to three times.
  gone() { ! kill -0 "$1" 2> /dev/null; }
  for try in 1 2 3; do
    xdotool windowfocus "$win" mousemove --window "$win" 400 300 key ctrl+q 2> /dev/null
    wait_until 5 gone $pid > /dev/null
    kill -0 $pid 2> /dev/null || break
    echo "(Ctrl+Q try $try: still open)" >&2
  done
  if kill -0 $pid 2> /dev/null; then
    echo "FAIL: the app did not close on Ctrl+Q"
    kill -TERM $pid
    wait_until 10 gone $pid > /dev/null
    kill -9 $pid 2> /dev/null; cat "$tmp/out.txt"  # what it says when stopped by SIGTERM
    exit 1
  fi
  wait $pid
  echo "exit $?" >> "$tmp/out.txt"
'
cat "$tmp/out.txt"
fail=0
grep -q "^exit 0$" "$tmp/out.txt" || { echo "FAIL: exit status"; fail=1; }
grep -q "window closed after" "$tmp/out.txt" || { echo "FAIL: no frames report"; fail=1; }
grep -q "it was paused" "$tmp/out.txt" || { echo "FAIL: the click on Pause did not reach the app"; fail=1; }
[ -f "$tmp/run/final/model.json" ] || { echo "FAIL: no final/ model saved"; fail=1; }
s=$(sed -n 's/.*learner stopped in \([0-9.]*\) s.*/\1/p' "$tmp/out.txt")
awk -v s="${s:-9}" 'BEGIN { exit !(s < 1.0) }' || { echo "FAIL: the learner took ${s:-?} s to stop"; fail=1; }
# On a 1280×720 screen the first window fits the screen's work area.
on_screen 1280x720 "$tmp/fit.txt" "fit.txt geom.txt" '
  bin=$1; tmp=$2; . "$3"
  "$bin" gui > "$tmp/fit.txt" 2>&1 &
  pid=$!
  window() {
    win=$(xdotool search --name "^rodcarry$" 2>/dev/null | head -1)
    [ -n "$win" ] || ! kill -0 $pid 2> /dev/null
  }
  # The first window is sized to the work area once it is mapped: read its
  # geometry until it fits (up to 10 s); the check below says what it was.
  fits() {
    xdotool getwindowgeometry --shell "$win" > "$tmp/geom.txt" 2> /dev/null
    ( . "$tmp/geom.txt" && [ $((X + WIDTH)) -le 1280 ] && [ $((Y + HEIGHT)) -le 720 ] && [ "$WIDTH" -ge 1000 ] )
  }
  win=""
  wait_until 30 window && [ -n "$win" ] && wait_until 10 fits > /dev/null
  kill $pid 2> /dev/null; wait $pid
'
if [ -s "$tmp/geom.txt" ]; then
  . "$tmp/geom.txt"
  [ $((X + WIDTH)) -le 1280 ] && [ $((Y + HEIGHT)) -le 720 ] && [ "$WIDTH" -ge 1000 ] ||
    { echo "FAIL: on a 1280x720 screen the window is ${WIDTH}x${HEIGHT} at $X,$Y"; fail=1; }
else
  echo "FAIL: no window on the 1280x720 screen: $(cat "$tmp/fit.txt")"; fail=1
fi
[ $fail = 0 ] && echo "gui smoke test passed"
exit $fail
