#!/usr/bin/env bash
# The main job, from a fresh clone: set-up, build, package the FMUs, and fly them.
# (Until the planner and the controllers land, the flight is an open-loop hover-and-tilt
# run of the plant FMU under fmpy.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-$root/out}"
started=$(date +%s)
stage() { printf '\n== %s\n' "$*"; }

stage "set-up"
bash scripts/setup.sh

stage "build (release)"
cargo build --release --workspace --quiet

stage "package the FMUs"
target/release/quadload fmu --out "$out/fmus"

stage "fly QuadLoadPlant.fmu under fmpy (open-loop hover and tilt)"
.venv/bin/python scripts/hover_and_tilt.py "$out/fmus/QuadLoadPlant.fmu" "$out"

echo
echo "results are in $out (wall time $(( $(date +%s) - started )) s)"
