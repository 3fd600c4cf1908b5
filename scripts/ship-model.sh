#!/usr/bin/env bash
# Copies a finished run into assets/models/NAME as a small run directory:
# config.toml, progress.csv, run.json, final/, best/ (with its selection.json) and
# checkpoints/step_<N>/ with weights.pt + model.json only (the resumable trainer state is
# left out to keep it small). It does not edit assets/models/index.toml.
# Usage: scripts/ship-model.sh RUN_DIR NAME
set -euo pipefail
usage() { echo "ship-model.sh: $1" >&2; exit 2; }
[ $# = 2 ] || usage "takes RUN_DIR NAME (got $# arguments)"
run="$1"
name="$2"
[ -f "$run/final/model.json" ] && [ -f "$run/final/weights.pt" ] && [ -f "$run/config.toml" ] &&
  [ -f "$run/progress.csv" ] ||
  usage "'$run' is not a finished run directory (accepted: one with config.toml, progress.csv and final/)"
# NAME is a folder under assets/models (replaced whole): segments of letters, digits, '_', '-'
# and '.', not starting with '.', joined by '/'.
[[ "$name" =~ ^[A-Za-z0-9_-][A-Za-z0-9._-]*(/[A-Za-z0-9_-][A-Za-z0-9._-]*)*$ ]] ||
  usage "NAME '$name' is not accepted (accepted: names like homogeneous or one-training/homogeneous)"
run="$(readlink -f "$run")"
cd "$(dirname "$0")/.."
dst="assets/models/$name"
# Neither may hold the other: the folder is removed before RUN_DIR is read.
case "$run/" in
  "$(readlink -m "$dst")"/*) usage "RUN_DIR '$run' is inside assets/models/$name, which is replaced" ;;
esac
case "$(readlink -m "$dst")/" in
  "$run"/*) usage "NAME '$name' is inside RUN_DIR '$run' (accepted: a folder outside the run)" ;;
esac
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
