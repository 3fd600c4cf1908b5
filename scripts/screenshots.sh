#!/usr/bin/env bash
# Writes the app's screenshots off-screen (OSMesa, no display needed):
# the app while training, placement with an invalid pose, a trajectory export
# and the 9 case-study starts as a grid. Usage: scripts/screenshots.sh BIN DIR
set -euo pipefail
[ $# = 2 ] || { echo "screenshots.sh: takes BIN DIR (got $# arguments)" >&2; exit 2; }
bin="$1"
out="$2"
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin" gui --headless --frames 600 --train homogeneous --out "$tmp/run" --screenshot "$out/app_training.png"
"$bin" gui --headless --frames 30 --train none --pose 4.2,1.7,0.785 --screenshot "$out/app_placement_invalid.png"
"$bin" render --model assets/models/homogeneous --case 3 --out "$out/trajectory_homogeneous_case3.png"
"$bin" render --model assets/models/homogeneous --all-cases --out "$out/cases_homogeneous.png"
