#!/usr/bin/env bash
# Faults and bad input, as a careful user meets them: full disks (a small
# tmpfs; needs root, skipped without), two trainings on one directory, a
# shell-looking --out, signals during a long validation, kills before the
# first checkpoint, damaged checkpoints, and input that must be refused with
# exit 2 and one line. Usage: fault_test.sh path/to/rodcarry
set -u
bin="$(readlink -f "$1")"
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
mnt=""
cleanup() {
  [ -n "$mnt" ] && umount "$mnt" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/lib.sh"
# Per-category tallies, printed at the end as a table.
declare -A cat_pass cat_fail
cat="setup"
section() { cat="$1"; cat_pass[$cat]=0; cat_fail[$cat]=0; order+=("$1"); }
order=()
ok() { pass=$((pass + 1)); cat_pass[$cat]=$((${cat_pass[$cat]:-0} + 1)); }
bad() { fail=$((fail + 1)); cat_fail[$cat]=$((${cat_fail[$cat]:-0} + 1)); echo "FAIL: $*"; }
tiny=(--set train.members=1 --set train.learning_starts=300 --set train.batch=32 --set train.replay_size=20000 --set train.num_envs=4
      --set train.demo_envs=1 --set train.checkpoint_every=2000 --set task.horizon=100 --set train.select_every=0)
model="$root/assets/models/homogeneous"

# --- 1-3. Full disks --------------------------------------------------------
section "full disks (PNG, checkpoint, progress)"
if [ "$(id -u)" = 0 ] && mkdir -p "$tmp/full" && mount -t tmpfs -o size=12m tmpfs "$tmp/full" 2>/dev/null; then
  mnt="$tmp/full"
  "$bin" render --model "$model" --case 3 --out "$tmp/good.png" >/dev/null
  fill() { dd if=/dev/zero of="$mnt/filler" bs=64k 2>/dev/null; sync; }
  unfill() { rm -f "$mnt/filler"; }
  cp "$tmp/good.png" "$mnt/keep.png"
  fill
  for args in "render --model $model --case 3 --out $mnt/keep.png" \
              "render --model $model --all-cases --out $mnt/keep.png" \
              "gui --headless --frames 2 --screenshot $mnt/keep.png"; do
    # shellcheck disable=SC2086
    env -u DISPLAY timeout 120 "$bin" $args >"$tmp/out" 2>"$tmp/err"
    st=$?
    if [ "$st" = 1 ] && [ "$(wc -l <"$tmp/err")" = 1 ] && grep -q "No space left" "$tmp/err" &&
       cmp -s "$mnt/keep.png" "$tmp/good.png" && ! ls "$mnt"/*.tmp.* >/dev/null 2>&1; then ok
    else bad "full disk, ${args%% *}: exit $st, $(head -c 300 "$tmp/err"), old PNG intact: $(cmp -s "$mnt/keep.png" "$tmp/good.png" && echo yes || echo no)"; fi
  done
  # reproduce on a full disk: fails, and leaves no empty or cut PNG.
  unfill
  mkdir -p "$mnt/rep"
  fill
  timeout 300 "$bin" reproduce --trials 5 --out "$mnt/rep" >"$tmp/out" 2>"$tmp/err"
  st=$?
  bad_png=$(find "$mnt/rep" -name '*.png' -size -100c | wc -l)
  [ "$st" != 0 ] && [ "$bad_png" = 0 ] && [ "$(wc -l <"$tmp/err")" = 1 ] && ok ||
    bad "reproduce on a full disk: exit $st, $bad_png broken PNGs, $(head -c 300 "$tmp/err")"
  unfill
  rm -rf "$mnt/rep"
  # The app's training on a full disk: the machine's failure (exit 1), not bad input.
  fill
  env -u DISPLAY timeout 120 "$bin" gui --headless --frames 2 --train homogeneous --out "$mnt/gui_run" "${tiny[@]}" >"$tmp/out" 2>"$tmp/err"
  st=$?
  [ "$st" = 1 ] && grep -q "No space left" "$tmp/err" && ok || bad "gui --train on a full disk: exit $st, $(head -c 300 "$tmp/err")"
  unfill
  rm -rf "$mnt/gui_run"
  # Training: the disk fills while it runs. It stops with one line, exit 1,
  # its last good checkpoint intact; with room again it resumes.
  "$bin" train --algo homogeneous --steps 400000 --out "$mnt/run2" "${tiny[@]}" --set train.save_memory=false >"$tmp/t.out" 2>"$tmp/t.err" &
  pid=$!
  wait_until 20 test -f "$mnt/run2/checkpoints/step_2000/trainer.json"
  fill
  wait_bounded $pid 120
  st=$?
  unfill
  if [ "$st" = 1 ] && [ "$(wc -l <"$tmp/t.err")" = 1 ] && grep -q "No space left" "$tmp/t.err" &&
     [ "$(head -1 "$mnt/run2/progress.csv")" = "episode,step,return,avg_return,success,epsilon,loss,mean_max_q,delta_q,wall_time" ] &&
     timeout 300 "$bin" train --resume "$mnt/run2" --steps 6000 >"$tmp/t2.out" 2>&1 && [ -f "$mnt/run2/final/weights.pt" ]; then
    ok
  else
    bad "training on a full disk: exit $st, $(head -c 300 "$tmp/t.err"); resume: $(tail -2 "$tmp/t2.out")"
  fi
  umount "$mnt" && mnt=""
else
  echo "(full-disk cases skipped: they need root to mount a tmpfs)"
fi

# --- 4. Two trainings, one directory ----------------------------------------
section "two trainings, one directory"
"$bin" train --algo homogeneous --steps 100000000 --out "$tmp/busy" "${tiny[@]}" >/dev/null 2>&1 &
pid=$!
wait_until 10 test -s "$tmp/busy/lock"
expect_error 2 "in use by process $pid" train --algo homogeneous --steps 100 --out "$tmp/busy"
expect_error 2 "in use by process $pid" train --resume "$tmp/busy"
kill -INT $pid
wait_bounded $pid 60 >/dev/null

# --- 4b. A stopped training counts no time while it is stopped --------------
# kill -STOP (or Ctrl-Z) for 5 s: progress.csv's wall_time, and so the run's
# recorded time and time to policy, leave those seconds out. Compared from
# the last row before the stop to the first after it (start-up and exit are
# not in either).
section "a stopped training's clock"
rm -rf "$tmp/stopped"
"$bin" train --algo homogeneous --steps 100000000 --out "$tmp/stopped" "${tiny[@]}" >"$tmp/stopped.out" 2>&1 &
pid=$!
lines() { grep -c "steps/s" "$tmp/stopped.out"; }
rows() { cat "$tmp/stopped/progress.csv" 2>/dev/null | wc -l; }
last_wall() { tail -1 "$tmp/stopped/progress.csv" | awk -F, '{ print $NF }'; }
rows_over() { [ "$(rows)" -gt "$1" ]; }
lines_over() { [ "$(lines)" -gt "$1" ]; }
# Until its SIGCONT handler (signal 18) is in and an episode is written.
wait_handler $pid 18
wait_until 60 rows_over 1
kill -STOP $pid
r0=$(date +%s.%N)
n0=$(rows)
l0=$(lines)
w0=$(last_wall)
sleep 5  # the stop's length is the input here, not a wait for the process
kill -CONT $pid
wait_until 60 rows_over "$n0"
r1=$(date +%s.%N)
w1=$(last_wall)
# The console's first line after the stop (one every 10 s of real time).
wait_until 30 lines_over "$l0"
kill -INT $pid
wait_bounded $pid 60 >/dev/null
if awk -v w0="$w0" -v w1="$w1" -v a="$r0" -v b="$r1" 'BEGIN { exit !(w1 >= w0 && w1 - w0 < (b - a) - 4) }'; then ok
else bad "stopped for 5 s: wall_time went $w0 -> $w1 s over $(awk -v a="$r0" -v b="$r1" 'BEGIN { print b - a }') s"; fi
# Its steps/s and ETA are the pace while running: at that step, by the
# training's own seconds (progress.csv), they give the step and the steps
# left. The stop lies inside the line's count (from the start), so counting
# it, about 4 s of running in 9, would read under half; the check tells the
# two apart while the stop is at least a tenth of the count (wall < 45 s).
line=$(grep "steps/s" "$tmp/stopped.out" | sed -n "$((l0 + 1))p")
step=$(echo "$line" | awk '{ print $2 }')
sps=$(echo "$line" | awk '{ for (i = 1; i < NF; ++i) if ($(i + 1) == "steps/s") print $i }')
eta=$(echo "$line" | awk '{ for (i = 1; i < NF; ++i) if ($i == "ETA") print $(i + 1) }')
wall=$(awk -F, -v s="$step" '$2 == s { print $NF; exit }' "$tmp/stopped/progress.csv")
if [ -n "$step" ] && [ -n "$sps" ] && [ -n "$eta" ] && [ -n "$wall" ] &&
   awk -v n="$step" -v r="$sps" -v e="$eta" -v w="$wall" 'BEGIN {
     q = r * w / n; p = e * n / ((100000000 - n) * w)
     exit !(w < 45 && q > 0.9 && q < 1.12 && p > 0.9 && p < 1.12) }'; then ok
else bad "the console's rate after a stop: '$line', the run's seconds at that step '$wall'"; fi

# --- 5. Nothing a user types reaches a shell -------------------------------
section "shell-looking paths"
cd "$tmp" || exit 1
odd="$tmp/X'\$(touch PWNED) '"
timeout 300 "$bin" reproduce --trials 5 --out "$odd" >"$tmp/odd.out" 2>&1
[ ! -e "$tmp/PWNED" ] && [ -f "$odd/report.md" ] && ok || bad "reproduce --out with quotes and \$( ): $(tail -2 "$tmp/odd.out")"
cd - >/dev/null || exit 1

# --- 6. Signals: SIGINT and SIGTERM during a long validation end the run
# within seconds (it stops at once and saves; on a quiet machine well under
# one second), not after the validation's minutes of trials
section "signals"
for sig in INT TERM; do
  "$bin" train --algo homogeneous --steps 100000000 --out "$tmp/val$sig" "${tiny[@]}" --set train.select_every=1000 \
    --set train.select_trials=100000 >"$tmp/val.out" 2>&1 &
  pid=$!
  wait_until 20 lines_at_least "$tmp/val$sig/progress.csv" 9
  sleep 1  # inside the 100,000-trial validation now
  t0=$(date +%s.%N)
  kill -$sig $pid
  wait_bounded $pid 30 >/dev/null
  st=$?
  dt=$(echo "$(date +%s.%N) - $t0" | bc)
  awk -v d="$dt" 'BEGIN { exit !(d < 5.0) }' && [ "$st" = 130 ] && [ -f "$tmp/val$sig/final/trainer.json" ] && ok ||
    bad "SIG$sig during validation: exit $st after $dt s"
done
# A SIGINT in the first moments of a background training (which starts with
# SIGINT ignored) is not lost: sent as soon as main has installed its handler
# (SigCgt), before the trainer is set up.
"$bin" train --algo homogeneous --steps 100000000 --out "$tmp/early" "${tiny[@]}" >/dev/null 2>&1 &
pid=$!
wait_handler $pid
kill -INT $pid
wait_bounded $pid 60 >/dev/null
[ $? = 130 ] && ok || bad "an early SIGINT was lost"
# ... and one sent while LibTorch is still being loaded (its library mapped,
# the dynamic loader relocating it: no code of the program runs then) is not
# lost either: the launcher (app/launcher.cpp) has its handler in before the
# load begins, and hands the signal on.
"$bin" train --algo homogeneous --steps 100000000 --out "$tmp/loading" "${tiny[@]}" >/dev/null 2>&1 &
pid=$!
wait_until --every 0.005 30 grep -qs libtorch_cpu /proc/$pid/maps
kill -INT $pid
wait_bounded $pid 60 >/dev/null
[ $? = 130 ] && ok || bad "a SIGINT during LibTorch's load was lost"

# --- 7. Killed before its first checkpoint ------------------------------------
section "killed before the first checkpoint"
"$bin" train --algo homogeneous --steps 100000000 --out "$tmp/young" "${tiny[@]}" --set train.checkpoint_every=100000000 >/dev/null 2>&1 &
pid=$!
wait_until 10 lines_at_least "$tmp/young/progress.csv" 4
kill -9 $pid
wait $pid 2>/dev/null
if timeout 120 "$bin" train --resume "$tmp/young" --steps 1200 >"$tmp/y.out" 2>&1 && grep -q "starting it over\|starting the run over\|starting .* over" "$tmp/y.out" &&
   [ -f "$tmp/young/final/weights.pt" ]; then ok; else bad "resume without a checkpoint: $(tail -2 "$tmp/y.out")"; fi
"$bin" train --algo homogeneous --steps 100000000 --out "$tmp/young2" "${tiny[@]}" --set train.checkpoint_every=100000000 >/dev/null 2>&1 &
pid=$!
wait_until 10 lines_at_least "$tmp/young2/progress.csv" 4
kill -9 $pid
wait $pid 2>/dev/null
expect_error 2 "force" train --algo homogeneous --steps 1200 --out "$tmp/young2" "${tiny[@]}"
timeout 120 "$bin" train --algo homogeneous --steps 1200 --out "$tmp/young2" --force "${tiny[@]}" >/dev/null 2>&1 &&
  [ -f "$tmp/young2/final/weights.pt" ] && ok || bad "--force over a run with no checkpoint"

# --- 8. A damaged newest checkpoint: the next older one is used ---------------
section "damaged newest checkpoint"
timeout 300 "$bin" train --algo homogeneous --steps 4200 --out "$tmp/dmg" "${tiny[@]}" >/dev/null 2>&1
for damage in truncate empty garbage; do
  rm -rf "$tmp/d_$damage" && cp -r "$tmp/dmg" "$tmp/d_$damage"
  f="$tmp/d_$damage/final/trainer.pt"
  case $damage in
    truncate) head -c 200 "$tmp/dmg/final/trainer.pt" >"$f" ;;
    empty) : >"$f" ;;
    garbage) head -c 5000 /dev/urandom >"$f" ;;
  esac
  if timeout 120 "$bin" train --resume "$tmp/d_$damage" --steps 6000 >"$tmp/d.out" 2>&1 &&
     grep -q "trainer.pt is unreadable" "$tmp/d.out" && grep -q "resuming .* from .*step_4000" "$tmp/d.out" &&
     ! grep -q "Exception raised from" "$tmp/d.out"; then ok; else bad "damaged trainer.pt ($damage): $(tail -3 "$tmp/d.out")"; fi
done
# A config.toml edited to contradict the checkpoint is refused, naming the key.
rm -rf "$tmp/edit" && cp -r "$tmp/dmg" "$tmp/edit"
sed -i 's/^reward_scale = .*/reward_scale = 0.5/' "$tmp/edit/config.toml"
expect_error 2 "train.reward_scale" train --resume "$tmp/edit" --steps 6000
# A hand-edited trainer.json (counters no run can have) is not trusted.
for edit in 's/"interactions": [0-9]*/"interactions": 100000000000000/' 's/"episodes": [0-9]*/"episodes": -1/'; do
  rm -rf "$tmp/ej" && cp -r "$tmp/dmg" "$tmp/ej"
  for d in "$tmp"/ej/final "$tmp"/ej/checkpoints/*; do sed -i "$edit" "$d/trainer.json"; done
  expect_error 2 "none of its checkpoints loads" train --resume "$tmp/ej" --steps 6000
done
# A progress.csv line that is not numbers.
rm -rf "$tmp/pc" && cp -r "$tmp/dmg" "$tmp/pc"
sed -i '3s/^[0-9]*,/x,/' "$tmp/pc/progress.csv"
expect_error 2 "progress.csv line 3" train --resume "$tmp/pc" --steps 6000

# --- 9. The run directory: --force, --out, a resume's history, locks -----------
section "run directory (force, out, history, locks)"
# A shipped run holds models but no trainer state: a resume is refused, and
# neither it nor its copy gets a lock file.
rm -f "$model/lock"
rm -rf "$tmp/ship" && cp -r "$model" "$tmp/ship"
expect_error 2 "no trainer state" train --resume "$tmp/ship"
[ ! -e "$tmp/ship/lock" ] && ok || bad "a refused resume left a lock file"
expect_error 2 "no trainer state" train --resume "$model"
[ ! -e "$model/lock" ] && ok || bad "a refused resume left $model/lock"
# Following its hint (--force) loses nothing: the old run is moved aside, whole.
timeout 120 "$bin" train --algo homogeneous --steps 1200 --out "$tmp/ship" --force "${tiny[@]}" >"$tmp/f.out" 2>&1
aside=$(ls -d "$tmp"/ship.replaced-* 2>/dev/null | head -1)
if [ -n "$aside" ] && cmp -s "$aside/final/weights.pt" "$model/final/weights.pt" &&
   [ -f "$aside/checkpoints/step_3000000/weights.pt" ] && [ -f "$aside/best/model.json" ] &&
   grep -q "moved to $aside" "$tmp/f.out" && [ -f "$tmp/ship/final/weights.pt" ]; then ok
else bad "--force on a run with models: $(tail -2 "$tmp/f.out")"; fi
# A folder of other things is no run: refused, with or without --force, untouched.
mkdir -p "$tmp/mine" && echo notes >"$tmp/mine/notes.txt"
expect_error 2 "holds no run" train --algo homogeneous --steps 1200 --out "$tmp/mine" "${tiny[@]}"
expect_error 2 "holds no run" train --algo homogeneous --steps 1200 --out "$tmp/mine" --force "${tiny[@]}"
if [ "$(ls "$tmp/mine")" = notes.txt ]; then
  ok
  # Only a build that refuses a folder of other things is given the root: one
  # that does not would write a run there.
  expect_error 2 "root" train --algo homogeneous --steps 1200 --out / "${tiny[@]}"
else bad "--out into a folder of other things wrote: $(ls "$tmp/mine")"; fi
# A history that contradicts the checkpoint is refused, naming the file and both values.
rm -rf "$tmp/h1" && cp -r "$tmp/dmg" "$tmp/h1" && head -3 "$tmp/dmg/progress.csv" >"$tmp/h1/progress.csv"
expect_error 2 "progress.csv holds 2 episodes" train --resume "$tmp/h1" --steps 6000
rm -rf "$tmp/h2" && cp -r "$tmp/dmg" "$tmp/h2"
for d in "$tmp"/h2/final "$tmp"/h2/checkpoints/*; do sed -i 's/"episodes": [0-9]*/"episodes": 2/' "$d/trainer.json"; done
expect_error 2 "records 2 episodes" train --resume "$tmp/h2" --steps 6000
rm -rf "$tmp/h3" && cp -r "$tmp/dmg" "$tmp/h3"
for d in "$tmp"/h3/final "$tmp"/h3/checkpoints/*; do sed -i 's/"interactions": [0-9]*/"interactions": 3000/' "$d/trainer.json"; done
expect_error 2 "after the 3000 interactions" train --resume "$tmp/h3" --steps 6000
rm -rf "$tmp/h4" && cp -r "$tmp/dmg" "$tmp/h4" && sed -i 's/"seed": [0-9]*/"seed": 77/' "$tmp/h4/run.json"
expect_error 2 "run.json's seed 77 differs from the seed 1" train --resume "$tmp/h4" --steps 6000
# A run still training (no final/ yet): eval names its newest checkpoint.
rm -rf "$tmp/h5" && cp -r "$tmp/dmg" "$tmp/h5" && rm -rf "$tmp/h5/final"
expect_error 2 "final/ does not exist yet.*checkpoints/step_4000" eval --model "$tmp/h5" --trials 1
# Killed before progress.csv: it resumes from nothing (its run.json seed).
rm -rf "$tmp/h6" && mkdir -p "$tmp/h6" && cp "$tmp/dmg/run.json" "$tmp/dmg/config.toml" "$tmp/h6/"
if timeout 120 "$bin" train --resume "$tmp/h6" --steps 1200 >"$tmp/h6.out" 2>&1 &&
   grep -q "starting the run over (seed 1)" "$tmp/h6.out" && [ -f "$tmp/h6/final/weights.pt" ]; then ok
else bad "resume of a run killed before its progress.csv: $(tail -2 "$tmp/h6.out")"; fi

# --- Input that must be refused: exit 2, one line ----------------------------
section "bad input refused (exit 2, one line)"
expect_error 2 "state-noise" eval --policy random --state-noise nan
expect_error 2 "action-random" eval --policy random --action-random NaN
expect_error 2 "fps" gui --headless --frames 1 --fps nan
expect_error 2 "seconds" bench env --seconds nan
expect_error 2 "size 4294967360x64" render --policy random --case 1 --size 4294967360x64 --out "$tmp/s.png"
expect_error 2 "seed" eval --policy random --seed 99999999999999999999999
expect_error 2 "not a regular file" eval --policy random --config "$tmp"
expect_error 2 "not a regular file" eval --policy random --config /dev/zero
expect_error 2 "empty value" train --algo homogeneous --out ""
expect_error 2 "empty value" render --policy random --case 1 --size "" --out "$tmp/s.png"
expect_error 2 "empty value" eval --policy random --pose ""
expect_error 2 "empty value" eval --policy random --config ""
expect_error 2 "contradicts --algo" train --algo homogeneous --set train.algo=centralized --out "$tmp/c"
expect_error 2 "replay memory" train --algo heterogeneous --set train.replay_size=100000000 --out "$tmp/m"
ln -s "$tmp/loop1" "$tmp/loop2" && ln -s "$tmp/loop2" "$tmp/loop1"
expect_error 2 "loop1" train --algo homogeneous --out "$tmp/loop1"
expect_error 2 "loop1" train --resume "$tmp/loop1"
expect_error 2 "loop1" eval --model "$tmp/loop1"
expect_error 2 "loop1" eval --policy random --presets "$tmp/loop1"
# Model files: sizes out of range, a version not known, weights that are a directory or /dev/zero.
for edit in 's/"hidden": 256/"hidden": 0/' 's/"hidden": 256/"hidden": -5/' 's/"hidden": 256/"hidden": 1000000000/' 's/"version": 1/"version": 7/'; do
  rm -rf "$tmp/mf" && cp -r "$model/final" "$tmp/mf" && sed -i "$edit" "$tmp/mf/model.json"
  expect_error 2 "model $tmp/mf" eval --model "$tmp/mf" --trials 1
  expect_error 2 "model $tmp/mf" gui --headless --frames 1 --model "$tmp/mf"
done
rm -rf "$tmp/mf" && cp -r "$model/final" "$tmp/mf" && rm "$tmp/mf/weights.pt" && mkdir "$tmp/mf/weights.pt"
expect_error 2 "not a regular file" eval --model "$tmp/mf" --trials 1
rm -rf "$tmp/mf" && cp -r "$model/final" "$tmp/mf" && ln -sf /dev/zero "$tmp/mf/weights.pt"
expect_error 2 "not a regular file" eval --model "$tmp/mf" --trials 1
# A value with a newline, and a huge one: still one line, shortened.
expect_error 2 "unknown key" eval --policy random --set "$(printf 'task.no\nkey=1')"
expect_error 2 "unknown key" eval --policy random --set "$(head -c 100000 /dev/zero | tr '\0' 'a')=1"
[ "$(wc -c <"$tmp/err")" -lt 1000 ] && ok || bad "a 100 kB value was echoed whole ($(wc -c <"$tmp/err") bytes)"
{ printf '[train]\nalgo = "'; head -c 5000000 /dev/zero | tr '\0' 'a'; printf '"\n'; } >"$tmp/huge.toml"
expect_error 2 "huge.toml" eval --policy random --config "$tmp/huge.toml"
[ "$(wc -c <"$tmp/err")" -lt 1000 ] && ok || bad "a 5 MB config value was echoed whole"
# Videos and value maps.
expect_error 2 "not exist" render --model "$model" --case 3 --video "$tmp/no/such/dir/v.mp4"
expect_error 2 "expected robot1, robot2, dq, action1 (or action) or action2" render --model "$model" --case 3 --value-map robot3 --out "$tmp/v.png"
env PATH=/nonexistent "$bin" render --model "$model" --case 3 --video "$tmp/v.mp4" >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] && [ "$(wc -l <"$tmp/err")" = 1 ] && grep -q "ffmpeg" "$tmp/err" && ok || bad "no ffmpeg: $(cat "$tmp/err")"
[ ! -e "$tmp/v.mp4" ] && [ ! -e "$tmp/v.png" ] && ! ls "$tmp"/v.mp4.tmp.* >/dev/null 2>&1 && ok || bad "a refused render left a file"
expect_error 2 "expected paper, any or tight" eval --policy random --starts anywhere

# --- Impossible starts and tasks: refused up front, never sampled forever ----
section "impossible starts and tasks"
expect_error 2 "task.start_clearance = 2" eval --policy random --trials 5 --starts tight --set task.start_clearance=2
expect_error 2 "task.start_clearance" render --policy random --starts tight --set task.start_clearance=0.6 --out "$tmp/t.png"
expect_error 2 "train.tight_starts: tight starts" train --algo homogeneous --steps 1000 --out "$tmp/tightrun" --set train.tight_starts=0.2 --set task.start_clearance=0.7
[ ! -e "$tmp/tightrun" ] && ok || bad "a refused training left $tmp/tightrun"
expect_error 2 "train.door_start_depth = 0.5" train --algo homogeneous --steps 1000 --out "$tmp/deep" --set task.start_clearance=0.4 --set train.door_start_depth=0.5
expect_error 2 "task.robot_radius = 1.0 .*task.door_width = 0.6" eval --policy random --trials 5 --set task.robot_radius=1 --set task.door_width=0.6
expect_error 2 "task.rod_length = 0.5 .*into each other" eval --policy random --trials 5 --set task.robot_radius=0.3 --set task.rod_length=0.5
# A start distribution that is barely possible is bounded: it ends (exit 0, or
# exit 2 naming the keys), within the time limit, never hangs.
timeout 120 "$bin" eval --policy random --trials 3 --starts tight --set task.start_clearance=0.4999 >"$tmp/out" 2>"$tmp/err"
st=$?
{ [ "$st" = 0 ] || { [ "$st" = 2 ] && grep -q "task.start_clearance" "$tmp/err"; }; } && ok ||
  bad "a barely possible tight distribution: exit $st, $(head -c 300 "$tmp/err")"

# --- Damaged model files: refused by name, never read past their end ---------
section "damaged model files"
damage() {  # damage KIND DIR: a copy of the shipped one-member model, damaged with python's zipfile
  rm -rf "$2" && cp -r "$root/assets/models/one-training/homogeneous/final" "$2"
  python3 - "$1" "$2" <<'PY'
import json, struct, sys, zipfile
kind, d = sys.argv[1], sys.argv[2]
w = d + "/weights.pt"
zin = zipfile.ZipFile(w)
items = [(i, zin.read(i.filename)) for i in zin.infolist()]
zin.close()
def rewrite(change):
    with zipfile.ZipFile(w, "w", zipfile.ZIP_STORED) as z:
        for i, data in items:
            z.writestr(i.filename, change(i.filename, data))
if kind == "short":      # a valid zip whose first tensor record is cut to half
    rewrite(lambda n, b: b[: len(b) // 2] if n.endswith("/data/0") else b)
elif kind == "nan":      # a NaN in the first tensor
    rewrite(lambda n, b: struct.pack("<f", float("nan")) + b[4:] if n.endswith("/data/0") else b)
elif kind == "inf":
    rewrite(lambda n, b: b[:8] + struct.pack("<f", float("inf")) + b[12:] if n.endswith("/data/1") else b)
elif kind == "flip":     # one byte of tensor data flipped, the CRC left as it was
    raw = bytearray(open(w, "rb").read())
    z = zipfile.ZipFile(w); info = z.getinfo([n for n in z.namelist() if n.endswith("/data/2")][0]); z.close()
    off = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    raw[off + 101] ^= 0x04
    open(w, "wb").write(bytes(raw))
elif kind in ("fewer", "more"):  # model.json declares one member fewer or more than the weights hold
    j = json.load(open(d + "/model.json"))
    key = "networks" if "networks" in j else "members"  # (files written before say "members")
    j[key] = j.get(key, 1) + (1 if kind == "more" else -1)
    json.dump(j, open(d + "/model.json", "w"))
PY
}
for kind in short flip nan inf; do
  damage $kind "$tmp/dm_$kind"
done
expect_error 2 "fewer bytes than its shape needs" eval --model "$tmp/dm_short" --trials 1
expect_error 2 "fails its CRC-32 check" eval --model "$tmp/dm_flip" --trials 1
expect_error 2 "holds NaN or infinite weights" eval --model "$tmp/dm_nan" --trials 1
expect_error 2 "holds NaN or infinite weights" eval --model "$tmp/dm_inf" --trials 1
expect_error 2 "holds NaN or infinite weights" render --model "$tmp/dm_nan" --case 3 --out "$tmp/nan.png"
expect_error 2 "model $tmp/dm_nan" gui --headless --frames 1 --model "$tmp/dm_nan"
# "members": one fewer than the weights hold (the shipped one-training model
# has 2: its final network and an older one), and one more.
damage fewer "$tmp/dm_m1"
expect_error 2 "weights.pt holds 'member1\." eval --model "$tmp/dm_m1" --trials 1
damage more "$tmp/dm_m2"
expect_error 2 "lacks 'member2\." eval --model "$tmp/dm_m2" --trials 1
# The same model twice: said (on stderr, so --json stays one object), and counted twice.
timeout 120 "$bin" eval --model "$model" --model "$model/" --trials 2 --json >"$tmp/out" 2>"$tmp/err"
[ $? = 0 ] && grep -q "is the same model as --model" "$tmp/err" && python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$tmp/out" && ok ||
  bad "eval --model A --model A: $(head -c 300 "$tmp/err")"

# --- Sweep files: refused at once, with bounded memory -------------------------
section "sweep files"
{ printf 'learners = ["homogeneous"]\nseeds = [1, 2]\n[grid]\n'
  for k in lr gamma tau eps_end shaping priority_beta door_starts; do printf '"train.%s" = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]\n' $k; done
} >"$tmp/big.toml"
# With 4 GB of address space at most (it took 5.7 GB before it was refused).
printf '#!/bin/sh\nulimit -v 4000000\nexec "%s" "$@"\n' "$bin" >"$tmp/limited" && chmod +x "$tmp/limited"
bin="$tmp/limited" expect_error 2 "more than 100000 jobs" sweep "$tmp/big.toml" --out "$tmp/bigsweep"
[ ! -e "$tmp/bigsweep" ] && ok || bad "a refused sweep made its directory"
# A training whose replay memories do not fit that address space (two members
# of 20 M transitions, about 6.4 GB): out of memory, exit 1, and no run
# directory left behind (the members are made before any file).
timeout 120 "$tmp/limited" train --algo homogeneous --steps 1000 --set train.replay_size=20000000 \
  --out "$tmp/oom" >"$tmp/oom.out" 2>"$tmp/oom.err" </dev/null
st=$?
[ "$st" = 1 ] && grep -q "out of memory" "$tmp/oom.err" && [ ! -e "$tmp/oom" ] && ok ||
  bad "train out of memory: exit $st, $(head -c 300 "$tmp/oom.err"), left: $(ls -A "$tmp/oom" 2>/dev/null | tr '\n' ' ')"
printf 'learners = ["homogeneous"]\nseeds = [1]\n[grid]\n"train.n_step" = [3, 5, 3]\n' >"$tmp/dup.toml"
expect_error 2 "the value 3 is listed twice" sweep "$tmp/dup.toml" --out "$tmp/dupsweep"
printf 'learners = ["homogeneous"]\nseeds = { from = 1, to = 3, step = 2 }\n' >"$tmp/step.toml"
expect_error 2 "seeds: unknown key 'step'" sweep "$tmp/step.toml" --out "$tmp/s2"
printf 'learners = ["homogeneous"]\nseeds = [1]\n[set]\n"train.algo" = "centralized"\n' >"$tmp/algo.toml"
expect_error 2 "\[set\] train.algo" sweep "$tmp/algo.toml" --out "$tmp/s3"
printf 'learners = ["homogeneous"]\nseeds = [1]\n[set]\n"train.n_step" = 1\n[grid]\n"train.n_step" = [3, 5]\n' >"$tmp/both.toml"
expect_error 2 "is also in \[set\]" sweep "$tmp/both.toml" --out "$tmp/s4"
printf 'learners = ["homogeneous"]\nseeds = [1]\n[eval]\nstarts = ["paper", "paper"]\n' >"$tmp/st.toml"
expect_error 2 "'paper' is listed twice" sweep "$tmp/st.toml" --out "$tmp/s5"
if command -v mpirun >/dev/null; then
  timeout 120 mpirun --allow-run-as-root --oversubscribe -np 2 "$bin" sweep "$tmp/dup.toml" --out "$tmp/mpisweep" >"$tmp/out" 2>"$tmp/err"
  [ "$(grep -c "listed twice" "$tmp/err")" = 1 ] && ok || bad "mpirun -np 2 with a bad sweep file: $(grep -c "listed twice" "$tmp/err") error lines"
fi

# --- Long loops honour Ctrl-C; exit codes -------------------------------------
section "stops and exit codes"
for what in env learner; do
  "$bin" bench $what --seconds 300 >/dev/null 2>"$tmp/err" &
  pid=$!
  wait_handler $pid
  kill -INT $pid
  wait_bounded $pid 30 >/dev/null
  st=$?
  [ "$st" = 130 ] && grep -q "interrupted" "$tmp/err" && ok || bad "bench $what ignored Ctrl-C: exit $st"
done
"$bin" eval --policy random --trials 10000000 >/dev/null 2>"$tmp/err" &
pid=$!
wait_handler $pid
kill -TERM $pid
wait_bounded $pid 30 >/dev/null
[ $? = 130 ] && ok || bad "eval ignored SIGTERM"
"$bin" reproduce --trials 100000 --out "$tmp/repint" >/dev/null 2>"$tmp/err" &
pid=$!
wait_handler $pid
kill -INT $pid
wait_bounded $pid 60 >/dev/null
st=$?
[ "$st" = 130 ] && ok || bad "reproduce on Ctrl-C: exit $st, $(head -c 200 "$tmp/err")"

# Output that cannot be written is the machine's failure (exit 1, one line);
# a reader that stops reading (| head) is none.
for args in "eval --policy random --trials 2" "eval --policy random --trials 2 --json" "config --reference"; do
  # shellcheck disable=SC2086
  timeout 120 "$bin" $args >/dev/full 2>"$tmp/err"
  st=$?
  [ "$st" = 1 ] && [ "$(wc -l <"$tmp/err")" = 1 ] && grep -q "No space left" "$tmp/err" && ok || bad "$args >/dev/full: exit $st, $(head -c 200 "$tmp/err")"
done
timeout 120 "$bin" config --reference 2>"$tmp/err" | head -1 >/dev/null
[ "${PIPESTATUS[0]}" = 0 ] && [ ! -s "$tmp/err" ] && ok || bad "config --reference | head: $(head -c 200 "$tmp/err")"
# A closed terminal (SIGHUP) stops cleanly; under nohup it does not.
"$bin" eval --policy random --trials 10000000 >/dev/null 2>&1 &
pid=$!
wait_handler $pid
kill -HUP $pid
wait_bounded $pid 30 >/dev/null
[ $? = 130 ] && ok || bad "SIGHUP did not stop eval cleanly"
nohup "$bin" eval --policy random --trials 10000000 >/dev/null 2>&1 &
pid=$!
wait_handler $pid
kill -HUP $pid
sleep 1  # the second it is given to act on the signal is the input here, not a wait
kill -0 $pid 2>/dev/null && ok || bad "nohup's SIGHUP was not left ignored"
kill -INT $pid
wait_bounded $pid 30 >/dev/null

# --- Video names: any name is a file name; stale temporaries cleaned ----------
section "video names"
if command -v ffmpeg >/dev/null; then
  mkdir -p "$tmp/vid" && cd "$tmp/vid" || exit 1
  for name in -x.mp4 case:3.mp4 file:x.mp4 "a b.mp4" pipe:1.mp4; do
    timeout 300 "$bin" render --policy random --case 3 --video="$name" --set task.horizon=20 >"$tmp/out" 2>"$tmp/err"
    st=$?
    [ "$st" = 0 ] && [ -s "./$name" ] && [ "$(ls | grep -c tmp)" = 0 ] && ok ||
      bad "render --video=$name: exit $st, $(head -c 200 "$tmp/err"), files: $(ls | tr '\n' ' ')"
    rm -f "./$name"
  done
  # A SIGKILLed render's temporaries are removed by the next render of that name.
  : >"v.mp4.tmp.999999999.mp4"; : >"v.mp4.tmp.999999999.log"; : >"other.mp4.tmp.999999999.mp4"
  timeout 300 "$bin" render --policy random --case 3 --video=v.mp4 --set task.horizon=20 >/dev/null 2>&1
  [ -s v.mp4 ] && [ ! -e v.mp4.tmp.999999999.mp4 ] && [ ! -e v.mp4.tmp.999999999.log ] && [ -e other.mp4.tmp.999999999.mp4 ] && ok ||
    bad "stale video temporaries: $(ls | tr '\n' ' ')"
  cd - >/dev/null || exit 1
fi

# --- Presets and failures files -------------------------------------------------
section "presets and failures"
# Control characters in a preset name do not reach the terminal raw.
printf '[[case]]\nname = "bell\\u0007 red\\u001b[31m c1\\u009b"\nx = 0\ny = 0\nphi = 0\n' >"$tmp/ctl.toml"
timeout 60 "$bin" eval --policy random --presets "$tmp/ctl.toml" >"$tmp/out" 2>"$tmp/err"
[ $? = 0 ] && ! grep -q "$(printf '[\a\033]')" "$tmp/out" && ! grep -q "$(printf '\xc2\x9b')" "$tmp/out" && grep -q 'bell\\x07' "$tmp/out" && ok ||
  bad "control characters in a preset name: $(cat -v "$tmp/out" | head -3)"
# --failures never writes a file --presets refuses: the first that fit, and a note.
timeout 600 "$bin" eval --policy random --trials 100000 --set task.horizon=2 --failures "$tmp/many.toml" >"$tmp/out" 2>"$tmp/err"
st=$?
[ "$st" = 0 ] && [ "$(stat -c %s "$tmp/many.toml")" -le $((16 << 20)) ] && grep -q "holds the first" "$tmp/err" &&
  timeout 600 "$bin" eval --policy random --presets "$tmp/many.toml" --trials 1 >/dev/null 2>&1 && ok ||
  bad "eval --failures with 100,000 failures: exit $st, $(stat -c %s "$tmp/many.toml") bytes, $(head -c 200 "$tmp/err")"

# --- Memory: eval streams its trials ------------------------------------------
section "memory"
rss() { /usr/bin/time -f %M "$bin" eval --policy random --trials "$1" --set task.horizon=1 2>&1 >/dev/null | tail -1; }
if [ -x /usr/bin/time ]; then
  small=$(rss 200000); large=$(rss 2000000)
  awk -v s="$small" -v l="$large" 'BEGIN { exit !(l < 1.3 * s) }' && ok ||
    bad "eval's memory grows with its trials: $small kB for 200,000, $large kB for 2,000,000"
fi

# --- Resume and train.save_memory ------------------------------------------
section "resume with train.save_memory = false"
rm -rf "$tmp/sm" && cp -r "$tmp/dmg" "$tmp/sm"
timeout 300 "$bin" train --resume "$tmp/sm" --steps 6000 --set train.save_memory=false >"$tmp/sm.out" 2>&1
st=$?
[ "$st" = 0 ] && ! grep -q "holds none" "$tmp/sm.out" && ok || bad "resume with save_memory=false: exit $st, $(grep -m1 "holds none\|resuming" "$tmp/sm.out")"

printf '%-42s %6s %8s\n' "category" "cases" "handled"
for c in "${order[@]}"; do
  printf '%-42s %6d %8d\n' "$c" $((${cat_pass[$c]} + ${cat_fail[$c]})) ${cat_pass[$c]}
done
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
