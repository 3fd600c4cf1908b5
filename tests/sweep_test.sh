#!/usr/bin/env bash
# rodcarry sweep as a user runs it: a 2-seed × 2-setting sweep of tiny
# trainings, its summary against `eval` of each run, a rerun that does no work,
# a changed final/ evaluated again, a kill midway and a rerun, the same sweep under mpirun (byte-identical
# summary.csv), bad sweep files, and a run trained under another config (and
# one upgraded to the current train.ensemble_lag). Usage: sweep_test.sh path/to/rodcarry
set -u
bin="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/lib.sh"

tiny='[set]
"train.members" = 1
"train.steps" = 6000
"train.num_envs" = 4
"train.demo_envs" = 1
"train.replay_size" = 10000
"train.batch" = 32
"train.learning_starts" = 500
"train.checkpoint_every" = 2000
"train.select_every" = 0
"task.horizon" = 150'
cat >"$tmp/sweep.toml" <<EOF
learners = ["homogeneous"]
seeds = [1, 2]
$tiny
[grid]
"train.n_step" = [1, 3]
[eval]
trials = 40
seed = 7
starts = ["paper", "any"]
EOF

# 1. The sweep: four runs and a summary.
if timeout 600 "$bin" sweep "$tmp/sweep.toml" --out "$tmp/s" --jobs 2 >"$tmp/s.out" 2>&1 &&
   [ "$(ls -d "$tmp"/s/runs/*/homogeneous__* | wc -l)" = 4 ] && [ -f "$tmp/s/report.md" ] &&
   [ "$(($(wc -l <"$tmp/s/summary.csv") - 1))" = 4 ] && ls "$tmp"/s/fig_learning_homogeneous.png >/dev/null; then
  ok
else
  bad "sweep: $(tail -5 "$tmp/s.out")"
fi
# Its report names the sweep file as seen from the report's directory.
[ "$(head -1 "$tmp/s/report.md")" = "# Sweep ../sweep.toml" ] && ok || bad "report header: $(head -1 "$tmp/s/report.md")"
# 2. Its numbers are what eval gives for each run's final model.
for run in "$tmp"/s/runs/*/homogeneous__*; do
  for starts in paper any; do
    want=$("$bin" eval --model "$run" --trials 40 --seed 7 --starts $starts --set task.horizon=150 --json |
           python3 -c 'import json,sys; print(json.load(sys.stdin)["success_rate"])')
    got=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print([c["success_rate"] for c in j["cells"] if c["starts"]==sys.argv[2]][0])' "$run/result.json" $starts)
    [ -n "$want" ] && [ "$want" = "$got" ] && ok || bad "$run $starts: sweep $got, eval $want"
  done
done
python3 - "$tmp/s/summary.csv" "$tmp/s" <<'PY' && ok || bad "summary means are not the seeds' mean"
import csv, json, sys, glob
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    rates = []
    for seed in (1, 2):
        j = json.load(open(f"{sys.argv[2]}/runs/{r['config']}/homogeneous__{seed}/result.json"))
        rates += [c["success_rate"] for c in j["cells"] if c["starts"] == r["starts"]]
    assert abs(float(r["mean_success"]) - sum(rates) / 2) < 1e-6, (r, rates)
PY
# 3. A rerun does no work.
before=$(find "$tmp/s/runs" -name result.json -newer "$tmp/s/summary.csv" | wc -l)
if timeout 120 "$bin" sweep "$tmp/sweep.toml" --out "$tmp/s" >"$tmp/r.out" 2>&1 && grep -q "0 to do" "$tmp/r.out" &&
   [ "$before" = 0 ]; then ok; else bad "rerun: $(cat "$tmp/r.out")"; fi
# A run whose final/ changed since it was evaluated (here its model.json,
# the same but for a trailing space) is evaluated again, and only it: the
# same numbers, under the new model's fingerprint.
run1="$tmp/s/runs/train.n_step=3/homogeneous__1"
cp "$tmp/s/summary.csv" "$tmp/summary.before"
fp() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["model"])' "$1/result.json"; }
fp_before=$(fp "$run1")
sed -i '$ s/$/ /' "$run1/final/model.json"
if timeout 300 "$bin" sweep "$tmp/sweep.toml" --out "$tmp/s" >"$tmp/r2.out" 2>&1 && grep -q "4 jobs, 1 to do" "$tmp/r2.out" &&
   cmp -s "$tmp/s/summary.csv" "$tmp/summary.before" && [ -n "$fp_before" ] && [ "$(fp "$run1")" != "$fp_before" ]; then
  ok
else
  bad "a changed final/ was not evaluated again: $(head -3 "$tmp/r2.out"), fingerprint $fp_before -> $(fp "$run1")"
fi
# 4. Killed midway (SIGKILL: no clean stop) and run again: the same summary.
"$bin" sweep "$tmp/sweep.toml" --out "$tmp/k" --jobs 1 >"$tmp/k1.out" 2>&1 &
pid=$!
wait_until 30 test -f "$tmp/k/runs/train.n_step=1/homogeneous__2/checkpoints/step_2000/trainer.json"
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
if timeout 600 "$bin" sweep "$tmp/sweep.toml" --out "$tmp/k" --jobs 2 >"$tmp/k2.out" 2>&1 &&
   cmp -s "$tmp/k/summary.csv" "$tmp/s/summary.csv"; then
  ok
else
  bad "kill and rerun: $(tail -3 "$tmp/k2.out"); $(diff "$tmp/k/summary.csv" "$tmp/s/summary.csv" | head -5); each run's final/ (the same weights?) and result: $(for r in "$tmp"/k/runs/*/*/; do
    id="${r#"$tmp"/k/runs/}"; cmp -s "$r/final/weights.pt" "$tmp/s/runs/$id/final/weights.pt" && w=same || w=differ
    echo "$id weights $w, trained $(grep -c . "$r/progress.csv") rows against $(grep -c . "$tmp/s/runs/$id/progress.csv");"; done)"
fi
# 5. Under MPI (3 ranks: one hands out, two train): byte-identical summary.csv.
if command -v mpirun >/dev/null; then
  timeout 600 mpirun --allow-run-as-root --oversubscribe -np 3 "$bin" sweep "$tmp/sweep.toml" --out "$tmp/m" >"$tmp/m.out" 2>&1
  if cmp -s "$tmp/m/summary.csv" "$tmp/s/summary.csv"; then ok; else bad "mpirun: $(tail -5 "$tmp/m.out")"; fi
else
  bad "mpirun is not installed (openmpi-bin)"
fi
# 6. Bad sweeps: exit 2, one line.
printf 'learners = ["homogeneous"\n' >"$tmp/broken.toml"
expect_error 2 "broken.toml" sweep "$tmp/broken.toml" --out "$tmp/x1"
printf 'learners = ["homogeneous"]\nseeds = [1]\n[grid]\n"train.nope" = [1, 2]\n' >"$tmp/key.toml"
expect_error 2 "unknown key 'train.nope'" sweep "$tmp/key.toml" --out "$tmp/x2"
printf 'learners = ["homogeneous"]\nseeds = []\n' >"$tmp/empty.toml"
expect_error 2 "seeds.*empty" sweep "$tmp/empty.toml" --out "$tmp/x3"
printf 'learners = ["greedy"]\nseeds = [1]\n' >"$tmp/learner.toml"
expect_error 2 "greedy" sweep "$tmp/learner.toml" --out "$tmp/x4"
sed 's/seeds = \[1, 2\]/seeds = [1, 3]/' "$tmp/sweep.toml" >"$tmp/changed.toml"
expect_error 2 "holds another sweep" sweep "$tmp/changed.toml" --out "$tmp/s"
# A superset (a third seed) is accepted and runs only the new jobs.
sed 's/seeds = \[1, 2\]/seeds = [1, 2, 3]/' "$tmp/sweep.toml" >"$tmp/more.toml"
if timeout 600 "$bin" sweep "$tmp/more.toml" --out "$tmp/s" --jobs 2 >"$tmp/more.out" 2>&1 && grep -q "6 jobs, 2 to do" "$tmp/more.out"; then
  ok
else
  bad "superset: $(head -3 "$tmp/more.out")"
fi

# A run trained under other defaults (here: its config.toml says another γ,
# as a run of an older rodcarry would) is refused, and nothing is written.
run="$tmp/k/runs/train.n_step=1/homogeneous__1"
sed -i 's/^gamma = [0-9.e-]*/gamma = 0.9/' "$run/config.toml"
sum_before=$(cksum "$tmp/k/sweep.json" "$tmp/k/summary.csv")
cp "$tmp/k/summary.csv" "$tmp/k.summary"
expect_error 2 "run train.n_step=1/homogeneous__1 was trained with another config (train.gamma = 0.995 (was 0.9))" \
  sweep "$tmp/sweep.toml" --out "$tmp/k"
[ "$(cksum "$tmp/k/sweep.json" "$tmp/k/summary.csv")" = "$sum_before" ] && ok || bad "a refused sweep rewrote sweep.json or summary.csv"
# A run whose config.toml predates a key (here train.ensemble_lag, whose
# default (the homogeneous learner's 750 k) is not what runs did before it) reads as that key's old behaviour,
# so it is not taken for a run of the default.
sed -i 's/^gamma = 0.9 /gamma = 0.995 /; /^ensemble_lag = /d' "$run/config.toml"
expect_error 2 "homogeneous__1 was trained with another config (train.ensemble_lag = 750000 (was 0))" \
  sweep "$tmp/sweep.toml" --out "$tmp/k"
[ "$(cksum "$tmp/k/sweep.json" "$tmp/k/summary.csv")" = "$sum_before" ] && ok || bad "a refused sweep (old run) rewrote sweep.json or summary.csv"
# The refusal names the resume that upgrades such a run (the key shapes only
# final/); after it the sweep takes the run, with the same numbers.
expect_error 2 "only its final/ depends on that key: rodcarry train --resume $run --set train.ensemble_lag=750000 brings the run to it (a complete run's final/ is rebuilt without training)" \
  sweep "$tmp/sweep.toml" --out "$tmp/k"
if timeout 120 "$bin" train --resume "$run" --set train.ensemble_lag=750000 >"$tmp/up.out" 2>&1 &&
   grep -q "final/ rebuilt for train.ensemble_lag = 750000, nothing trained" "$tmp/up.out" &&
   timeout 300 "$bin" sweep "$tmp/sweep.toml" --out "$tmp/k" >"$tmp/k3.out" 2>&1 && cmp -s "$tmp/k/summary.csv" "$tmp/k.summary"; then
  ok
else
  bad "upgrading an old run: $(cat "$tmp/up.out"; tail -2 "$tmp/k3.out")"
fi

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
