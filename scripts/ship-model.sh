#!/usr/bin/env bash
# Copies a finished run into assets/models/NAME as a small run directory:
# config.toml, progress.csv, run.json, final/, best/ and checkpoints/step_<N>/ with weights.pt +
# model.json only (the resumable trainer state is left out to keep it small).
# Usage: scripts/ship-model.sh RUN_DIR NAME
set -euo pipefail
run="$1"
name="$2"
cd "$(dirname "$0")/.."
dst="assets/models/$name"
rm -rf "$dst"
mkdir -p "$dst/final"
cp "$run/config.toml" "$run/progress.csv" "$dst/"
[ -f "$run/run.json" ] && cp "$run/run.json" "$dst/"  # its seed and members' seeds
cp "$run/final/weights.pt" "$run/final/model.json" "$dst/final/"
if [ -f "$run/best/model.json" ]; then  # the validation-selected model (train.select_every)
  mkdir -p "$dst/best"
  cp "$run/best/weights.pt" "$run/best/model.json" "$run/best/selection.json" "$dst/best/"
fi
for c in "$run"/checkpoints/step_*; do
  [ -d "$c" ] || continue
  cmp -s "$c/weights.pt" "$run/final/weights.pt" && continue  # the same model as final/
  mkdir -p "$dst/checkpoints/$(basename "$c")"
  cp "$c/weights.pt" "$c/model.json" "$dst/checkpoints/$(basename "$c")/"
done
du -sh "$dst"
