#!/usr/bin/env bash
# The command line as a user runs it: exit codes, one-line messages that name
# the bad value, and JSON that adds up. Usage: cli_test.sh path/to/rodcarry
set -u
bin="$1"
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/lib.sh"

expect_error 2 "trials" eval --policy random --trials -5
expect_error 2 "abc" eval --policy random --trials abc
expect_error 2 "'abc' is not an integer .*(see rodcarry eval --help)" eval --policy random --trials abc
expect_error 2 "--frobnicate" eval --policy random --frobnicate
# An unknown option is named with its command, even when a required argument is missing too.
for sub in sweep bench reproduce ensemble; do
  expect_error 2 "unknown option --x for \`rodcarry $sub\`" $sub --x
done
expect_error 2 "unknown command 'frobnicate' (accepted: gui, train, eval" frobnicate
expect_error 2 "robot 2.*west wall" eval --policy random --pose -4.0,0,0
expect_error 2 "robot 1.*overlaps the east wall" eval --policy random --pose 4.9,0,1.5707963
expect_error 2 "not a number" eval --policy random --pose 1,zz,0
expect_error 2 "degrees as 90deg" eval --policy random --pose 0,0,90°
expect_error 2 "--model PATH or --policy random" eval --trials 3
expect_error 2 "greedy" eval --policy greedy
expect_error 2 "unknown key 'task.nope'" eval --policy random --set task.nope=1
expect_error 2 "task.horizon" eval --policy random --set task.horizon=-1
expect_error 2 "no such file" eval --policy random --presets "$tmp/none.toml"
printf '[[case]]\nname = "ok"\nx = 0.0\ny = 0.0\nphi = 0.0\n[[case]]\nname = "in the wall"\nx = 4.5\ny = 0.0\nphi = 0.0\n' >"$tmp/broken.toml"
expect_error 2 "broken.toml: entry 2 ('in the wall')" eval --policy random --presets "$tmp/broken.toml"
printf '[task]\nhorizon = "long"\n' >"$tmp/cfg.toml"
expect_error 2 "task.horizon" eval --policy random --config "$tmp/cfg.toml"
expect_error 2 "env" bench physics
expect_error 2 "--fps" bench gui --fps 0
expect_error 2 "--map: foo not in {dq,none}" bench gui --map foo
expect_error 2 "--learner-nice: '30' is not an integer in" bench gui --learner-nice 30

# --version prints the project's version (CMakeLists.txt's) and exits 0, without starting the app.
want_version="rodcarry $(sed -n 's/^project(rodcarry VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")"
[ "$(timeout 30 "$bin" --version)" = "$want_version" ] && ok || bad "--version: $(timeout 30 "$bin" --version 2>&1), want $want_version"

# A good run: JSON whose outcomes add up to the trials.
if out=$("$bin" eval --policy random --trials 50 --seed 1 --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); o=j["outcomes"]; assert j["trials"]==50 and o["success"]+o["wall"]+o["timeout"]==50 and j["seed"]==1' "$out"; then
  ok
else
  bad "eval --json: $out"
fi
# The rate's 95 % Wilson interval, in the JSON and on the text line.
wilson='import json,math,sys; j=json.loads(sys.argv[1]); k=j["outcomes"]["success"]; n=j["trials"]; z=1.959963984540054; c=(k+z*z/2)/(n+z*z); h=z*math.sqrt(k*(n-k)/n+z*z/4)/(n+z*z); lo,hi=j["success_interval95"]; assert 0<k<n and abs(lo-(c-h))<1e-9 and abs(hi-(c+h))<1e-9 and lo<j["success_rate"]<hi, j; print("%.3f–%.3f" % (lo, hi))'
if out=$("$bin" eval --model "$root/assets/models/homogeneous" --trials 40 --seed 3 --starts any --json) &&
   iv=$(python3 -c "$wilson" "$out") &&
   "$bin" eval --model "$root/assets/models/homogeneous" --trials 40 --seed 3 --starts any | grep -q "; 95 % interval $iv)"; then
  ok
else
  bad "eval: the success rate's 95 % interval: $out"
fi
# A given start replayed by the greedy policy has one outcome: no interval;
# with state noise its trials are draws again.
if out=$("$bin" eval --model "$root/assets/models/homogeneous" --pose 0,0,0 --trials 20 --json) &&
   python3 -c 'import json,sys; assert "success_interval95" not in json.loads(sys.argv[1])' "$out" &&
   ! "$bin" eval --model "$root/assets/models/homogeneous" --pose 0,0,0 --trials 20 | grep -q "interval" &&
   out=$("$bin" eval --model "$root/assets/models/homogeneous" --pose 0,0,0 --trials 20 --state-noise 0.3 --json) &&
   python3 -c 'import json,sys; assert len(json.loads(sys.argv[1])["success_interval95"]) == 2' "$out"; then
  ok
else
  bad "eval: an interval for a replayed start: $out"
fi
if out=$("$bin" eval --policy random --presets "$root/assets/presets/cases.toml" --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["trials"]==9 and len(j["cases"])==9' "$out"; then
  ok
else
  bad "eval --presets --json: $out"
fi
if out=$("$bin" eval --policy random --pose 0,0,0 --json) &&
   python3 -c 'import json,sys; assert json.loads(sys.argv[1])["trials"]==1' "$out"; then ok; else bad "eval --pose: $out"; fi
# Angles in degrees with a deg suffix are the same start as in radians.
if a=$("$bin" eval --model "$root/assets/models/homogeneous" --pose 0.5,-1,30deg,100deg,-20deg --json) &&
   b=$("$bin" eval --model "$root/assets/models/homogeneous" --pose 0.5,-1,0.5235987755982988,1.7453292519943295,-0.3490658503988659 --json) &&
   python3 - "$a" "$b" <<'PY'; then ok; else bad "eval --pose in degrees: $a / $b"; fi
import json, sys
a, b = (json.loads(x) for x in sys.argv[1:])
for j in (a, b):  # all but the timing and the start's name (its text) must agree
    del j["seconds"]
    for c in j["cases"]: del c["name"]
assert a["trials"] == 1 and a == b, (a, b)
PY
if out=$("$bin" bench env --seconds 0.3 --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["env_steps_per_s"]>0 and j["substeps_per_env_step"]==10' "$out"; then
  ok
else
  bad "bench env --json: $out"
fi
# The config the tool prints loads back as it is.
"$bin" config >"$tmp/resolved.toml" && "$bin" config --config "$tmp/resolved.toml" | cmp -s - "$tmp/resolved.toml" && ok || bad "config round trip"
"$bin" config --reference | cmp -s - <(sed -n '/^| key/,/^$/p' "$root/docs/config.md" | sed '/^$/d') && ok || bad "docs/config.md is out of date: regenerate with rodcarry config --reference"
# scripts/ship-model.sh refuses what it cannot ship (one line, exit 2) and
# touches no shipped model: a missing argument, a folder that is no finished
# run, a NAME that leaves assets/models, a run shipped over itself and a NAME
# inside the run.
sum_models() { find "$root/assets/models" -type f -print0 | sort -z | xargs -0 cat | md5sum; }
before=$(sum_models)
for args in "" "$tmp/nothing homogeneous" "$root/assets/models/homogeneous ../../x" "$root/assets/models/homogeneous homogeneous" \
  "$root/assets/models/homogeneous homogeneous/final"; do
  # shellcheck disable=SC2086
  timeout 60 bash "$root/scripts/ship-model.sh" $args >"$tmp/out" 2>"$tmp/err"
  st=$?
  [ "$st" = 2 ] && [ "$(wc -l <"$tmp/err")" = 1 ] && grep -q "^ship-model.sh: .*accepted\|^ship-model.sh: takes\|replaced$" "$tmp/err" && ok ||
    bad "ship-model.sh $args: exit $st, $(head -c 300 "$tmp/err")"
done
[ "$(sum_models)" = "$before" ] && ok || bad "a refused ship-model.sh changed assets/models"

# Training: a short run, resumed, interrupted; bad learner input. One member
# (train.members = 1) of one network per memory (train.ensemble = 1) unless a
# check says otherwise: the learners' own profiles (two networks
# homogeneous, three members the others) have their own checks below.
fast=(--set train.members=1 --set train.ensemble=1 --set train.mirror=false --set train.learning_starts=300 --set train.batch=32 --set train.replay_size=20000 --set train.num_envs=4 --set train.demo_envs=1
      --set train.checkpoint_every=2000 --set task.horizon=100 --set train.select_every=1000 --set train.select_trials=8)
# bench gui: the UI draws --fps frames a second for --seconds, beside a real training;
# off-screen nobody acts, so it is calm throughout: at most 8 a second (ui::kCalmFps).
if out=$(env -u DISPLAY "$bin" bench gui --fps 10 --seconds 0.5 --json "${fast[@]}") &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["fps"]==10 and j["frames"]==4 and j["calm_frames"]==4 and j["train_steps_per_s_with_ui"]>0 and 0<j["frame_cpu_ms_mean"]<=j["frame_ms_mean"]+1e-6 and j["learner_nice"]==5 and j["value_map_shown"]=="dq", j' "$out"; then
  ok
else
  bad "bench gui --fps 10: $out"
fi
if "$bin" train --algo homogeneous --seed 3 --steps 2400 --out "$tmp/run" "${fast[@]}" >"$tmp/train.out" 2>&1 &&
   [ -f "$tmp/run/final/weights.pt" ] && [ -f "$tmp/run/checkpoints/step_2000/model.json" ] &&
   grep -q "validation at step 1000: greedy success" "$tmp/train.out" &&
   python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["trials"]==8 and 0<=j["success_rate"]<=1 and j["interactions"]>=1000' "$tmp/run/best/selection.json" &&
   [ -f "$tmp/run/best/weights.pt" ] &&
   [ "$(head -1 "$tmp/run/progress.csv")" = "episode,step,return,avg_return,success,epsilon,loss,mean_max_q,delta_q,wall_time" ]; then
  ok
else
  bad "train: $(cat "$tmp/train.out")"
fi
rows_before=$(($(wc -l <"$tmp/run/progress.csv") - 1))
if "$bin" train --resume "$tmp/run" --steps 4800 >"$tmp/resume.out" 2>&1 && grep -q "resuming" "$tmp/resume.out" &&
   python3 -c 'import json,sys; assert json.load(open(sys.argv[1]))["interactions"] >= 4800' "$tmp/run/final/model.json" &&
   [ "$(($(wc -l <"$tmp/run/progress.csv") - 1))" -gt "$rows_before" ] &&
   python3 - "$tmp/run/progress.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
eps = [int(r["episode"]) for r in rows]
assert eps == list(range(1, len(eps) + 1)), "episodes must continue without gaps or repeats"
PY
then ok; else bad "resume: $(cat "$tmp/resume.out")"; fi
# A resume that changes nothing (the run is done) leaves config.toml as it
# was, a note of the user's in it included; one that changes a key rewrites it.
echo "# lr sweep, second try" >>"$tmp/run/config.toml"
sum_before=$(cksum <"$tmp/run/config.toml")
if "$bin" train --resume "$tmp/run" >"$tmp/noop.out" 2>&1 && [ "$(cksum <"$tmp/run/config.toml")" = "$sum_before" ] &&
   grep -q '^steps = 4800 ' "$tmp/run/config.toml"; then
  ok
else
  bad "a resume that changes nothing rewrote config.toml: $(cat "$tmp/noop.out")"
fi
# train.ensemble_lag shapes only final/: resuming a complete run with another
# lag rebuilds final/ without training (the final network with the newest
# checkpoint at least that much older), and with 0 the network alone again.
cp -r "$tmp/run/final" "$tmp/alone"
cp "$tmp/run/progress.csv" "$tmp/progress.before"
ens_eval() { "$bin" eval "$@" --trials 30 --seed 4 --starts any --json | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["success_rate"], j["outcomes"])'; }
if "$bin" train --resume "$tmp/run" --set train.ensemble_lag=2000 >"$tmp/lag.out" 2>&1 &&
   grep -q "final/ is the ensemble of the final network and the one of .*step_2000 (2000 interactions)" "$tmp/lag.out" &&
   grep -q "final/ rebuilt for train.ensemble_lag = 2000, nothing trained" "$tmp/lag.out" &&
   grep -q '"networks": 2' "$tmp/run/final/model.json" && grep -q '^ensemble_lag = 2000 ' "$tmp/run/config.toml" &&
   cmp -s "$tmp/run/progress.csv" "$tmp/progress.before" &&
   [ "$(ens_eval --model "$tmp/run")" = "$(ens_eval --model "$tmp/alone" --model "$tmp/run/checkpoints/step_2000")" ]; then
  ok
else
  bad "resume with another train.ensemble_lag: $(cat "$tmp/lag.out")"
fi
if "$bin" train --resume "$tmp/run" --set train.ensemble_lag=0 >"$tmp/lag0.out" 2>&1 && ! grep -q '"networks"' "$tmp/run/final/model.json" &&
   [ "$(ens_eval --model "$tmp/run")" = "$(ens_eval --model "$tmp/alone")" ]; then
  ok
else
  bad "resume back to train.ensemble_lag 0: $(cat "$tmp/lag0.out")"
fi
expect_error 2 "cannot change train.lr = 0.001 (was 3e-04): a resume may change only train.steps" \
  train --resume "$tmp/run" --set train.lr=0.001
expect_error 2 "not a run directory" train --resume "$tmp"
# A resume to fewer interactions than trained would leave config.toml
# describing another run: refused, config.toml as it was.
sum_before=$(cksum <"$tmp/run/config.toml")
expect_error 2 "train.steps 3000 is fewer than the 4800 interactions it has already trained; accepted: 4800 or more" \
  train --resume "$tmp/run" --steps 3000
[ "$(cksum <"$tmp/run/config.toml")" = "$sum_before" ] && ok || bad "a refused shorter resume rewrote config.toml"
expect_error 2 "differs from the run's algorithm" train --resume "$tmp/run" --algo centralized --steps 9000
expect_error 2 "already holds a run" train --algo homogeneous --steps 100 --out "$tmp/run"
expect_error 2 "greedy" train --algo greedy
# Ctrl-C mid-training: exits cleanly and leaves a checkpoint.
"$bin" train --algo centralized --steps 100000000 --out "$tmp/intr" "${fast[@]}" >"$tmp/intr.out" 2>&1 &
pid=$!
# Signalled once it trains (an episode in progress.csv): a signal sent while
# the program is still being loaded finds SIGINT ignored, as a background job
# of a non-interactive shell starts, before main installs its handler.
wait_until 60 lines_at_least "$tmp/intr/progress.csv" 2
kill -INT $pid
wait_bounded $pid 60
st=$?
if [ "$st" = 130 ] && grep -q "interrupted" "$tmp/intr.out" && ls "$tmp"/intr/checkpoints/step_*/trainer.json >/dev/null 2>&1 &&
   [ -f "$tmp/intr/final/weights.pt" ]; then ok; else bad "Ctrl-C: exit $st, $(cat "$tmp/intr.out")"; fi
# Two members (the homogeneous default): one `train`, two trainings side by side (one
# thread each), one model, their ensemble; a resume continues both and may
# not change how many there are.
if "$bin" train --algo heterogeneous --seed 5 --steps 1200 --out "$tmp/two" "${fast[@]}" --set train.members=2 >"$tmp/two.out" 2>&1 &&
   grep -q "^trained heterogeneous: 2 members of 1200 interactions each (2400 in all), [0-9]* episodes in .*; their ensemble in $tmp/two/final" "$tmp/two.out" &&
   python3 - "$tmp/two" <<'PY'
import json, sys, csv
d = sys.argv[1]
run = json.load(open(d + "/run.json"))
assert run["members"] == 2 and run["member_seeds"][0] == 5 and run["member_seeds"][1] != 5, run
m = json.load(open(d + "/final/model.json"))
assert m["networks"] == 2 and m["trainings"] == 2 and m["interactions"] == 1200, m
for k in (1, 2):
    mk = json.load(open(d + "/final/member%d/model.json" % k))
    assert "trainings" not in mk and mk["interactions"] == 1200, mk
rows = list(csv.DictReader(open(d + "/progress.csv")))
assert [int(r["episode"]) for r in rows] == list(range(1, len(rows) + 1)) and m["episodes"] == len(rows), (m, len(rows))
PY
then ok; else bad "train with two members: $(cat "$tmp/two.out")"; fi
"$bin" train --resume "$tmp/two" --steps 2400 >"$tmp/two2.out" 2>&1 &&
  grep -q "^resuming $tmp/two from $tmp/two/final (1200 interactions per member, 2 members, [0-9]* episodes)" "$tmp/two2.out" &&
  grep -q "2 members of 2400 interactions each (4800 in all)" "$tmp/two2.out" && ok || bad "resume of two members: $(cat "$tmp/two2.out")"
expect_error 2 "cannot change train.members = 1 (was 2)" train --resume "$tmp/two" --set train.members=1
expect_error 2 "train.episodes = 100 with train.members = 3: members end at different interaction counts" \
  train --algo heterogeneous --episodes 100 --out "$tmp/episodes2"
[ ! -e "$tmp/episodes2" ] && ok || bad "a refused --episodes left $tmp/episodes2"
# Bad models: missing, truncated, of the wrong size.
expect_error 2 "no such file" eval --model "$tmp/nothing"
cp -r "$tmp/run/final" "$tmp/trunc" && head -c 300 "$tmp/run/final/weights.pt" >"$tmp/trunc/weights.pt"
expect_error 2 "truncated" eval --model "$tmp/trunc" --trials 1
cp -r "$tmp/run/final" "$tmp/wrong" && sed -i 's/"obs_size": 18/"obs_size": 20/' "$tmp/wrong/model.json"
expect_error 2 "obs_size 20" eval --model "$tmp/wrong" --trials 1
if out=$("$bin" eval --model "$tmp/run" --trials 20 --json) &&
   python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["trials"]==20 and "delta_q" in j' "$out"; then
  ok
else
  bad "eval --model: $out"
fi

# An ensemble of models: a model with itself acts as the model alone, and
# unlike models are refused.
a=$("$bin" eval --model "$tmp/run" --trials 40 --seed 2 --json) &&
  b=$("$bin" eval --model "$tmp/run" --model "$tmp/run/final" --trials 40 --seed 2 --json) &&
  python3 -c 'import json,sys; a,b=map(json.loads,sys.argv[1:]); assert a["success_rate"]==b["success_rate"] and a["outcomes"]==b["outcomes"] and len(b["model"])==2, (a,b)' "$a" "$b" &&
  ok || bad "eval of a model with itself: $a / $b"
expect_error 2 "its algorithm centralized differs from .*homogeneous" eval --model "$tmp/run" --model "$root/assets/models/centralized" --trials 1

# Headless trajectory images: a real PNG, and bad sizes / outputs leave no file.
if "$bin" render --model "$tmp/run" --pose 0,0,1.5707963 --out "$tmp/fig.png" --size 800x600 >/dev/null &&
   python3 -c 'import sys; d=open(sys.argv[1],"rb").read(24); assert d[:8]==b"\x89PNG\r\n\x1a\n"; import struct; w,h=struct.unpack(">II", d[16:24]); assert (w,h)==(800,600)' "$tmp/fig.png"; then
  ok
else
  bad "render"
fi
expect_error 2 "--size 0x0" render --policy random --case 1 --out "$tmp/a.png" --size 0x0
expect_error 2 "--size 100000x100000" render --policy random --case 1 --out "$tmp/a.png" --size 100000x100000
expect_error 2 "not exist" render --policy random --case 1 --out "$tmp/no/such/dir/a.png"
expect_error 2 "cases 1 to 9" render --policy random --case 12 --out "$tmp/a.png"
expect_error 2 "obs_size 20" render --model "$tmp/wrong" --case 1 --out "$tmp/a.png"
[ ! -e "$tmp/a.png" ] && ! ls "$tmp"/*.tmp.* >/dev/null 2>&1 && ok || bad "a refused render left a file behind"

# An episode as MP4 (through ffmpeg): ffprobe sees H.264 at the asked size and
# 20 frames/s, one frame per environment step plus the start. (The model here
# and in the ensemble checks below: the one-training homogeneous run, 2 networks.)
model="$root/assets/models/one-training/homogeneous"
steps=$("$bin" eval --model "$model" --pose 0,0,1.5707963 --json | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j.get("mean_steps_success", 0))')
if "$bin" render --model "$model" --pose 0,0,1.5707963 --video "$tmp/ep.mp4" --size 640x480 >/dev/null 2>"$tmp/v.err" &&
   probe=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=codec_name,width,height,avg_frame_rate,nb_read_frames -of json "$tmp/ep.mp4") &&
   python3 -c 'import json,sys; s=json.loads(sys.argv[1])["streams"][0]; n=float(sys.argv[2]); assert s["codec_name"]=="h264" and (s["width"],s["height"])==(640,480) and s["avg_frame_rate"]=="20/1" and n>0 and abs(int(s["nb_read_frames"])-(n+1))<=1, (s, n)' "$probe" "$steps"; then
  ok
else
  bad "render --video: $(cat "$tmp/v.err") ${probe:-}"
fi
! ls "$tmp"/*.tmp* "$tmp"/.*.tmp* >/dev/null 2>&1 && ok || bad "render --video left a temporary file"
expect_error 2 "not exist" render --model "$model" --case 1 --video "$tmp/no/such/dir/ep.mp4"
env PATH=/nonexistent "$bin" render --model "$model" --case 1 --video "$tmp/noff.mp4" >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] && grep -q "ffmpeg" "$tmp/err" && [ ! -e "$tmp/noff.mp4" ] && ok || bad "render --video without ffmpeg: exit $rc, $(cat "$tmp/err")"
# A value map of the room, and start distributions by name.
if "$bin" render --model "$model" --pose 0,0,1.5707963 --value-map dq --out "$tmp/vm.png" --size 900x700 >/dev/null &&
   python3 -c 'import sys,struct; d=open(sys.argv[1],"rb").read(24); assert d[:8]==b"\x89PNG\r\n\x1a\n"; assert struct.unpack(">II", d[16:24])==(900,700)' "$tmp/vm.png"; then
  ok
else
  bad "render --value-map"
fi
expect_error 2 "robot1, robot2, dq, action1 (or action) or action2" render --model "$model" --case 1 --value-map speed --out "$tmp/vm2.png"
expect_error 2 "paper, any or tight" eval --policy random --starts corners
expect_error 2 "train.tight_starts = 0.8 and train.paper_starts = 0.3 add up to more than 1" train --algo homogeneous --out "$tmp/tight_share" --set train.tight_starts=0.8
[ ! -e "$tmp/tight_share" ] && ok || bad "a refused train --out left a directory"
for d in paper any tight; do
  out=$("$bin" eval --policy random --trials 30 --seed 3 --starts $d --json) &&
    python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["starts"]==sys.argv[2] and j["trials"]==30' "$out" $d && ok || bad "eval --starts $d: $out"
done
a=$("$bin" eval --policy random --trials 200 --seed 3 --starts paper --json) b=$("$bin" eval --policy random --trials 200 --seed 3 --starts any --json)
[ "$a" != "" ] && [ "$(echo "$a" | python3 -c 'import json,sys; print(json.load(sys.stdin)["outcomes"])')" != "$(echo "$b" | python3 -c 'import json,sys; print(json.load(sys.stdin)["outcomes"])')" ] && ok || bad "--starts any gave the paper starts' outcomes"

# eval --failures: the trials that failed, as a presets file that replays them.
expect_error 2 "f.txt: expected a .toml file" eval --policy random --trials 3 --failures "$tmp/f.txt"
expect_error 2 "directory $tmp/none does not exist" eval --policy random --trials 3 --failures "$tmp/none/f.toml"
[ ! -e "$tmp/f.txt" ] && ok || bad "a refused --failures wrote a file"
# Root may write everywhere by access(); the file system says otherwise.
expect_error 2 "cannot be created\|is not writable" eval --policy random --trials 3 --failures /proc/rodcarry_f.toml
expect_error 2 "cannot be created (File name too long)" eval --policy random --trials 3 --failures "$tmp/$(printf 'a%.0s' $(seq 250)).toml"
cp "$root/assets/presets/cases.toml" "$tmp/mine.toml"
expect_error 2 "that is the --presets file being run" eval --policy random --presets "$tmp/mine.toml" --failures "$tmp/./mine.toml"
cmp -s "$root/assets/presets/cases.toml" "$tmp/mine.toml" && ok || bad "a refused --failures changed the presets file"
if out=$("$bin" eval --model "$root/assets/models/heterogeneous" --trials 100 --seed 7 --starts any --failures "$tmp/fails.toml" --json) &&
   again=$("$bin" eval --model "$root/assets/models/heterogeneous" --presets "$tmp/fails.toml" --json) &&
   python3 - "$out" "$again" "$tmp/fails.toml" <<'PY'
import json, re, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
n = a["failures"]["count"]
assert a["failures"]["file"] == sys.argv[3], a
assert n == a["outcomes"]["wall"] + a["outcomes"]["timeout"] and n > 0, a
assert b["trials"] == n and b["outcomes"]["success"] == 0, b
for c in b["cases"]:
    m = re.fullmatch(r"any starts, seed 7, trial \d+: (wall) \(robot (\d), [a-z ]+, step (\d+)\)|"
                     r"any starts, seed 7, trial \d+: (timeout) \((\d+) steps\)", c["name"])
    assert m, c["name"]
    if m.group(1):
        assert c["outcome"] == "wall" and c["wall_robot"] == int(m.group(2)) and c["steps"] == int(m.group(3)), c
    else:
        assert c["outcome"] == "timeout" and c["steps"] == int(m.group(5)), c
PY
then ok; else bad "eval --failures did not replay: $out / $again"; fi
# A failures file of more than 9 starts as a grid: about square, the image
# grown to keep its cells legible, and a --size too small for them refused.
"$bin" eval --policy random --trials 16 --seed 7 --starts any --failures "$tmp/f16.toml" >/dev/null
n16=$(grep -c '^\[\[case\]\]' "$tmp/f16.toml")
expect_error 2 "^rodcarry: --size 600x600: $n16 starts in 4 columns and 4 rows need at least 970x1028" \
  render --policy random --presets "$tmp/f16.toml" --all-cases --size 600x600 --out "$tmp/g16.png"
[ ! -e "$tmp/g16.png" ] && ok || bad "a refused grid wrote its PNG"
"$bin" render --policy random --presets "$tmp/f16.toml" --all-cases --out "$tmp/g16.png" | grep -q "wrote $tmp/g16.png (1610x1788)" &&
  [ -s "$tmp/g16.png" ] && ok || bad "render --all-cases of $n16 failures: not a 4 by 4 grid of 400 px cells"

# Several models packed into one: the same policy as eval's ensemble of them.
if "$bin" ensemble --model "$model" --model "$tmp/run" --out "$tmp/ens" >"$tmp/ens.out" 2>&1 &&
   python3 -c 'import json,sys; m=json.load(open(sys.argv[1]+"/model.json")); s=json.load(open(sys.argv[1]+"/sources.json"))["sources"]; assert m["networks"]==3 and m["trainings"]==2 and [x["networks"] for x in s]==[2,1], (m, s)' "$tmp/ens" &&
   a=$("$bin" eval --model "$tmp/ens" --trials 30 --seed 7 --starts any --json) &&
   b=$("$bin" eval --model "$model" --model "$tmp/run" --trials 30 --seed 7 --starts any --json) &&
   python3 -c 'import json,sys; a,b=(json.loads(x) for x in sys.argv[1:]); k=["success_rate","outcomes","mean_steps_success"]; assert [a.get(x) for x in k]==[b.get(x) for x in k], (a, b)' "$a" "$b"; then
  ok
else
  bad "ensemble: $(cat "$tmp/ens.out") ${a:-} ${b:-}"
fi
sum_before=$(cat "$tmp"/ens/* | cksum)
expect_error 2 "exists; accepted: a directory that does not exist yet" ensemble --model "$model" --model "$model" --out "$tmp/ens"
[ "$(cat "$tmp"/ens/* | cksum)" = "$sum_before" ] && ok || bad "a refused ensemble changed the existing --out"
expect_error 2 "is given once: accepted: --model given 2 or more times" ensemble --model "$model" --out "$tmp/ens1"
expect_error 2 "cannot create a directory there\|is not writable\|cannot be created" ensemble --model "$model" --model "$model" --out /proc/rodcarry_ens
# --out DIR/ writes DIR; the same model twice is said; a killed run's staging directory is removed.
mkdir -p "$tmp/ens_slash.tmp.4000000/final" && touch "$tmp/ens_other.tmp.4000000"
"$bin" ensemble --model "$model" --model "$model" --out "$tmp/ens_slash/" >"$tmp/slash.out" 2>&1 && [ -f "$tmp/ens_slash/model.json" ] &&
  grep -q "is the same model as --model" "$tmp/slash.out" && [ -f "$tmp/ens_other.tmp.4000000" ] && rm "$tmp/ens_other.tmp.4000000" &&
  ! ls -d "$tmp"/ens_slash*.tmp.* "$tmp"/ens_slash/.tmp.* >/dev/null 2>&1 && ok || bad "ensemble --out DIR/: $(cat "$tmp/slash.out")"
expect_error 2 "its algorithm centralized differs" ensemble --model "$model" --model "$root/assets/models/centralized" --out "$tmp/ens2"
nine=(); for i in 1 2 3 4 5 6 7 8 9; do nine+=(--model "$model"); done
expect_error 2 "18 networks is too large: at most 16" ensemble "${nine[@]}" --out "$tmp/ens3"
[ ! -e "$tmp/ens1" ] && [ ! -e "$tmp/ens2" ] && [ ! -e "$tmp/ens3" ] && ! ls -d "$tmp"/ens*.tmp.* >/dev/null 2>&1 && ok ||
  bad "a refused ensemble left a directory"
# Each learner's default model (assets/models/index.toml): one training
# command of the default profile, its final/ the ensemble of its members'
# networks and their older snapshots (1 training of 2 networks, 4 networks
# homogeneous and centralized; 3 trainings, 6 networks heterogeneous), solving
# the 9 cases, as assets/models/README.md says.
for spec in homogeneous:4:1 heterogeneous:6:3 centralized:4:1; do
  IFS=: read -r a nets trainings <<<"$spec"
  m="$root/assets/models/$a"
  grep -q "^$a = \"$a\"$" "$root/assets/models/index.toml" || bad "index.toml does not name $a as its default"
  if out=$("$bin" eval --model "$m" --presets "$root/assets/presets/cases.toml" --json) &&
     python3 -c 'import json,sys; j=json.load(open(sys.argv[1]+"/final/model.json")); assert j.get("networks", j.get("members"))==int(sys.argv[4]) and j.get("trainings", 1)==int(sys.argv[5]) and j["algorithm"]==sys.argv[3], j; e=json.loads(sys.argv[2]); assert e["outcomes"]["success"]==9, e["outcomes"]' "$m" "$out" "$a" "$nets" "$trainings"; then
    ok
  else
    bad "$m: not $nets $a networks of $trainings trainings solving the 9 cases: $out"
  fi
done

# The app off-screen: the real loop with training running, a PNG of the last
# frame, frame-time figures; bad sizes, outputs and models refused.
if env -u DISPLAY "$bin" gui --headless --frames 20 --screenshot "$tmp/app.png" --train homogeneous --out "$tmp/guirun" >"$tmp/gui.out" 2>&1 &&
   grep -q "frame time ms" "$tmp/gui.out" && grep -q "^training" "$tmp/gui.out" &&
   [ -f "$tmp/guirun/final/model.json" ] &&
   python3 -c 'import sys,struct; d=open(sys.argv[1],"rb").read(24); assert d[:8]==b"\x89PNG\r\n\x1a\n"; w,h=struct.unpack(">II", d[16:24]); assert w>=1280 and h>=720' "$tmp/app.png"; then
  ok
else
  bad "gui --headless: $(cat "$tmp/gui.out")"
fi
# --out without --train names the directory of a run started in the app: none is, so none is made.
if env -u DISPLAY "$bin" gui --headless --frames 5 --screenshot "$tmp/app2.png" --out "$tmp/guilater" >"$tmp/gui2.out" 2>&1 &&
   [ -f "$tmp/app2.png" ] && [ ! -e "$tmp/guilater" ]; then ok; else bad "gui --out without --train: $(cat "$tmp/gui2.out")"; fi
# Ctrl-C mid-training: the learner stops within a second and saves the run.
env -u DISPLAY "$bin" gui --headless --frames 100000 --train homogeneous --out "$tmp/guiint" >"$tmp/guiint.out" 2>&1 &
pid=$!
# Training is under way once a few episodes are logged (a condition, up to 60 s).
wait_until 60 lines_at_least "$tmp/guiint/progress.csv" 4
kill -INT $pid
wait_bounded $pid 60
st=$?
if [ "$st" = 130 ] && [ -f "$tmp/guiint/final/trainer.json" ] &&
   awk '/learner stopped in/ { s = $4 } END { exit !(s != "" && s < 1.0) }' "$tmp/guiint.out"; then
  ok
else
  bad "gui Ctrl-C: exit $st, $(cat "$tmp/guiint.out")"
fi
DISPLAY= WAYLAND_DISPLAY= expect_error 2 "no display" gui
expect_error 2 "--size 0x0" gui --headless --frames 2 --size 0x0 --screenshot "$tmp/b.png"
expect_error 2 "--size 100000x100000" gui --headless --frames 2 --size 100000x100000 --screenshot "$tmp/b.png"
expect_error 2 "at least 1280x720" gui --headless --frames 2 --size 640x480 --screenshot "$tmp/b.png"
# One range for gui --size, said the same way below the image limit and below the app's.
expect_error 2 "from 1280x720 to 8192x8192" gui --headless --frames 2 --size 64x64 --screenshot "$tmp/b.png"
expect_error 2 "from 1280x720 to 8192x8192" gui --headless --frames 2 --size 32x32 --screenshot "$tmp/b.png"
# --ui-scale takes the scales as numbers.
env -u DISPLAY timeout 120 "$bin" gui --headless --frames 1 --ui-scale 1.0 --screenshot "$tmp/scale.png" >/dev/null 2>&1 && [ -s "$tmp/scale.png" ] && ok ||
  bad "gui --ui-scale 1.0 was refused"
expect_error 2 "not exist" gui --headless --frames 2 --screenshot "$tmp/no/such/dir/b.png"
expect_error 2 "obs_size 20" gui --headless --frames 2 --model "$tmp/wrong" --screenshot "$tmp/b.png"
expect_error 2 "truncated" gui --headless --frames 2 --model "$tmp/trunc" --screenshot "$tmp/b.png"
expect_error 2 "broken.toml" gui --headless --frames 2 --presets "$tmp/broken.toml" --screenshot "$tmp/b.png"
expect_error 2 "broken.toml" render --policy random --case 1 --presets "$tmp/broken.toml" --out "$tmp/b.png"
[ ! -e "$tmp/b.png" ] && ok || bad "a refused gui run left a PNG behind"

# Cross-play (eval --partner): `same` is the model alone, number for number;
# the JSON names both robots' controllers; bad partners are refused in one line.
h1="$root/assets/models/one-training/homogeneous" he1="$root/assets/models/one-training/heterogeneous"
if a=$("$bin" eval --model "$h1" --trials 100 --seed 7 --starts any --json) &&
   b=$("$bin" eval --model "$h1" --trials 100 --seed 7 --starts any --json --partner same) &&
   python3 - "$a" "$b" "$h1" <<'PY'; then ok; else bad "eval --partner same differs from eval: $a / $b"; fi
import json, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
m = sys.argv[3] + "/final"  # a run directory: its final model
assert b["controllers"] == {"robot1": m, "robot2": m} and b["model"] == m, b
assert b["partner"] == {"controller": "same", "robot": 2, "epsilon": 0.0}, b
for j in (a, b):
    for k in ("seconds", "controllers", "partner"):
        j.pop(k, None)
assert json.dumps(a) == json.dumps(b), (a, b)  # the same numbers, to the last digit
PY
if s=$("$bin" eval --model "$h1" --partner scripted --trials 100 --seed 7 --starts any --json) &&
   x=$("$bin" eval --model "$h1" --partner "$he1" --partner-robot 1 --trials 100 --seed 7 --starts any --json) &&
   r=$("$bin" eval --model "$h1" --partner random --trials 100 --seed 7 --starts any --json) &&
   n=$("$bin" eval --model "$h1" --partner-epsilon 0.3 --trials 100 --seed 7 --starts any --json) &&
   python3 - "$a" "$s" "$x" "$r" "$n" "$h1" "$he1" <<'PY'; then ok; else bad "eval --partner: $s / $x / $r / $n"; fi
import json, sys
a, s, x, r, n = (json.loads(v) for v in sys.argv[1:6])
h1, he1 = sys.argv[6] + "/final", sys.argv[7] + "/final"
assert s["controllers"] == {"robot1": h1, "robot2": "scripted"}, s
assert "delta_q" not in s and len(s["success_interval95"]) == 2  # no Q-values for the scripted robot
assert x["controllers"] == {"robot1": he1, "robot2": h1} and x["partner"]["robot"] == 1, x
assert "delta_q" in x  # two decentralized networks: ΔQ between them
assert r["controllers"]["robot2"] == "random" and r["success_rate"] < a["success_rate"] - 0.3, r
assert n["controllers"] == {"robot1": h1, "robot2": h1} and n["partner"]["epsilon"] == 0.3, n
for j in (s, x, r, n):
    o = j["outcomes"]
    assert o["success"] + o["wall"] + o["timeout"] == 100
PY
"$bin" eval --model "$h1" --partner scripted --trials 20 --seed 7 --starts any |
  grep -q "^robot 1: $h1/final; robot 2: scripted$" && ok || bad "eval --partner: the text names both controllers"
mkdir -p "$tmp/not_a_model"
expect_error 2 "^rodcarry: --partner $tmp/nope: no such file or directory (accepted: same, scripted, random, or a model or run directory)" eval --model "$h1" --partner "$tmp/nope" --trials 3
expect_error 2 "^rodcarry: --partner scriptd: .*(accepted: same, scripted, random" eval --model "$h1" --partner scriptd --trials 3
expect_error 2 "^rodcarry: --partner $tmp/not_a_model: not a model or run directory" eval --model "$h1" --partner "$tmp/not_a_model" --trials 3
expect_error 2 "partner-robot" eval --model "$h1" --partner scripted --partner-robot 3 --trials 3
expect_error 2 "partner-epsilon" eval --model "$h1" --partner-epsilon 1.5 --trials 3
# The scripted controller alone (--policy scripted), and with a partner.
if s=$("$bin" eval --policy scripted --trials 50 --seed 7 --starts any --json) &&
   p=$("$bin" eval --policy scripted --partner random --trials 50 --seed 7 --starts any --json) &&
   python3 - "$s" "$p" <<'PY'; then ok; else bad "eval --policy scripted: $s / $p"; fi
import json, sys
s, p = json.loads(sys.argv[1]), json.loads(sys.argv[2])
assert s["model"] == "scripted" and s["success_rate"] > 0.4 and "delta_q" not in s, s
assert p["controllers"] == {"robot1": "scripted", "robot2": "random"}, p
assert p["success_rate"] < s["success_rate"], p
PY

# reproduce: a report with every table and at least 4 figures, whose cells are
# what eval gives for the same model and seed.
if "$bin" reproduce --budget quick --trials 20 --out "$tmp/rep" >"$tmp/rep.out" 2>&1 &&
   [ "$(ls "$tmp"/rep/*.png | wc -l)" -ge 4 ] &&
   for h in "## Training" "## Success rate" "## Robustness" "## Cooperation" "## Case study: the 9 presets" "## Partners: cross-play" "## Findings"; do
     grep -q "^$h" "$tmp/rep/report.md" || exit 1; done &&
   grep -q "^The diagonal (bold: a controller with a copy of itself) equals each controller's own success" "$tmp/rep/report.md"; then
  ok
else
  bad "reproduce quick: $(tail -3 "$tmp/rep.out")"
fi
# Its machine line names the BLAS and its kernels (of the process that wrote it), as bench learner does.
kernel=$(timeout 120 "$bin" bench learner --seconds 1 --json |
         python3 -c 'import json,sys; print(json.load(sys.stdin)["blas_kernel"])')
if [ "${kernel#OpenBLAS }" != "$kernel" ] &&
   grep -qF -- "- Machine: " "$tmp/rep/report.md" &&
   grep -F -- "- Machine: " "$tmp/rep/report.md" | grep -qF ", no GPU used, $kernel, host "; then
  ok
else
  bad "reproduce machine line: '$(grep -F -- "- Machine: " "$tmp/rep/report.md")' against bench learner's '$kernel'"
fi
want=$("$bin" eval --model "$root/assets/models/one-training/heterogeneous" --trials 20 --seed 7 --json |
       python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.3f" % j["success_rate"])')
got=$(awk '/^## Success rate/ { on = 1 } on && /^\| heterogeneous \|/ { print $4; exit }' "$tmp/rep/report.md")
[ -n "$want" ] && [ "$want" = "$got" ] && ok || bad "reproduce's heterogeneous success $got differs from eval's $want"
# Its cross-play cells are what eval --partner gives (the default homogeneous model with a scripted robot 2).
want=$("$bin" eval --model "$root/assets/models/homogeneous" --partner scripted --trials 20 --seed 7 --starts any --json |
       python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.3f" % j["success_rate"])')
got=$(awk -F'|' '/^## Partners/ { on = 1 } on && /^\| homogeneous \|/ { print $6; exit }' "$tmp/rep/report.md" | awk '{ print $1 }')
[ -n "$want" ] && [ "$want" = "$got" ] && ok || bad "reproduce's homogeneous × scripted $got differs from eval's $want"
# A rerun takes every cell from the cache.
"$bin" reproduce --budget quick --trials 20 --out "$tmp/rep" >"$tmp/rep2.out" 2>&1 &&
  grep -q "0 cells run" "$tmp/rep/report.md" && ok || bad "reproduce rerun did not reuse its cells"
# A model that changed since its cells were made (here the shipped
# homogeneous model swapped for the short run above) has its cells made again,
# and only its: the report shows the new model's success.
mkdir "$tmp/assets" && cp -r "$root/assets/config" "$root/assets/presets" "$root/assets/models" "$tmp/assets/" &&
  rm -rf "$tmp/assets/models/one-training/homogeneous" && cp -r "$tmp/run" "$tmp/assets/models/one-training/homogeneous" && rm -f "$tmp/assets/models/one-training/homogeneous/lock"
total=$(ls "$tmp/rep/cells" | wc -l)
mine=$(ls "$tmp/rep/cells" | grep -c '^homogeneous_')
want=$("$bin" eval --model "$tmp/run" --trials 20 --seed 7 --json | python3 -c 'import json,sys; print("%.3f" % json.load(sys.stdin)["success_rate"])')
if RODCARRY_ASSETS="$tmp/assets" "$bin" reproduce --budget quick --trials 20 --out "$tmp/rep" >"$tmp/rep3.out" 2>&1 &&
   grep -q "($mine cells run, $((total - mine)) from the cache" "$tmp/rep/report.md" && [ "$mine" -gt 0 ] &&
   [ "$(awk '/^## Success rate/ { on = 1 } on && /^\| homogeneous \|/ { print $4; exit }' "$tmp/rep/report.md")" = "$want" ]; then
  ok
else
  bad "reproduce after a model changed: $(grep -o '([0-9]* cells run[^)]*' "$tmp/rep/report.md"), $mine of $total expected; $(tail -2 "$tmp/rep3.out")"
fi
touch "$tmp/afile"
expect_error 2 "is a file" reproduce --out "$tmp/afile"
expect_error 2 "not writable" reproduce --out /proc/rodcarry
expect_error 2 "budget" reproduce --out "$tmp/rep3" --budget huge

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
