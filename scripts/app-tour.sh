#!/usr/bin/env bash
# The app's interactive screenshots, taken as a user makes them: a real
# window under Xvfb, driven with xdotool (clicks at the 1280x800 layout's
# widget positions), captured with ImageMagick's import.
#   a hand pulling robot 1 during an episode (the pushed steps shaded),
#   a branch from that episode beside its original,
#   the ΔQ value map under a placed start,
#   the model versions of a run (its checkpoints' curves and replays).
# Usage: scripts/app-tour.sh BIN OUTDIR RUN_DIR   (a run with checkpoints every 250 k over 3 M: assets/models/homogeneous)
set -euo pipefail
bin="$(readlink -f "$1")"
out="$(readlink -f "$2")"
run="$3"  # typed into the app as given (relative to the current directory)
mkdir -p "$out"
for t in xvfb-run xdotool import; do command -v $t >/dev/null || { echo "$t is not installed"; exit 1; }; done
xvfb-run -a -s "-screen 0 1400x900x24" bash -s "$bin" "$out" "$run" <<'EOF'
set -u
bin=$1; out=$2; run=$3
start() {  # start ARGS...: the app in its own window; sets $pid and $win
  "$bin" gui --size 1280x800 "$@" >/dev/null 2>&1 &
  pid=$!
  win=""
  for i in $(seq 300); do
    win=$(xdotool search --name "^rodcarry$" 2>/dev/null | head -1)
    [ -n "$win" ] && break
    sleep 0.1
  done
  [ -n "$win" ] || { echo "no window"; exit 1; }
  sleep 3
}
shot() { xdotool mousemove 700 620; sleep 0.4; import -window "$win" "$out/$1"; }
stop() { kill $pid; wait $pid 2>/dev/null || true; }

# 1. A hand pulls robot 1 away from the policy for about 2 s, at real time.
start --pose 0.5,-1.5,0.3
xdotool mousemove 918 84 click 1; sleep 0.4                                                   # the Training tab
xdotool mousemove 959 159 click 1; sleep 0.4; xdotool mousemove 930 223 click 1; sleep 0.4   # speed: ×1 real time (the third item)
xdotool mousemove 995 84 click 1; sleep 0.5                                                   # the Placement tab
# Robot 1 is at (515, 209) in the follow view of that start (26 px discs):
# run the policy from the placement, then pull it up and to the left.
xdotool mousemove 970 253 click 1 sleep 0.03 mousemove 515 209 mousedown 1 sleep 0.2 \
  mousemove 505 189 sleep 0.3 mousemove 484 150 sleep 0.5 mousemove 466 121 sleep 1.0 mouseup 1
sleep 9
xdotool key f; sleep 0.3                           # the whole room: the pull and the way out
shot app_perturbation.png
# 2. Replay that episode and branch from step 3: the policy alone from there.
xdotool mousemove 1066 84 click 1; sleep 0.5       # the Replay tab
xdotool mousemove 960 158 click 1; sleep 0.5       # the newest episode
xdotool mousemove 1006 366 click 1; sleep 0.4      # step ≈ 3 (the slider, right of Play and Pin)
xdotool mousemove 1116 410 click 1; sleep 9        # Branch here
xdotool mousemove 960 158 click 1; sleep 0.5       # replay the branch
xdotool mousemove 1180 366 click 1; sleep 0.5      # near its end (the view still the whole room: F toggles, so not again)
shot app_branch.png
stop
# 3. The ΔQ value map under a placed start.
start --pose 0.5,-1.5,0.3
xdotool mousemove 66 18 click 1; sleep 0.5; xdotool mousemove 30 102 click 1; sleep 1.5
shot app_value_map.png
stop
# 4. A run's model versions: its checkpoints, their curves on one episode.
start --model "$run"
xdotool mousemove 1125 84 click 1; sleep 0.5       # the Model tab
xdotool mousemove 1040 201 click 1; sleep 0.2      # the versions field: the run, Enter
xdotool type --delay 5 "$run"; xdotool key Return; sleep 1.5
# The list has 14 versions (checkpoints every 250 k over 3 M, best, final):
# 1 M, 2 M and 3 M, then scrolled to its end, best and final.
for y in 320 420 520; do xdotool mousemove 898 $y click 1; sleep 0.2; done
xdotool mousemove 1000 400; for k in 1 2 3 4 5; do xdotool click 5; sleep 0.1; done; sleep 0.5
for y in 490 515; do xdotool mousemove 898 $y click 1; sleep 0.2; done
xdotool mousemove 603 466 click 1; sleep 0.5       # the Model versions plot
xdotool mousemove 1066 84 click 1; sleep 0.5       # the Replay tab
xdotool mousemove 960 158 click 1; sleep 2         # the newest episode, under each version
shot app_model_versions.png
stop
EOF
