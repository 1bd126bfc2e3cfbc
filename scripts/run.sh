#!/usr/bin/env bash
# The main job, from a fresh clone: set-up, build, package the FMUs, an open-loop
# hover-and-tilt run of the plant FMU under fmpy, and `quadload demo`: the paper's experiments
# (plans, FMUs, SSP packages, closed-loop flights with LQR and MPC under our master, figures,
# report.md / report.html), then a robustness campaign (`quadload sweep`, 240 flights under
# gusts and sensor noise: summary, success maps, results.csv / results.parquet).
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

stage "quadload demo: the paper's experiments, figures and report"
target/release/quadload demo --out "$out/demo"

stage "quadload sweep: a robustness campaign over the window plan (gusts x sensor noise, LQR and MPC)"
target/release/quadload sweep scenarios/sweeps/disturbances.toml --out "$out/sweep" --quiet

echo
echo "report: $out/demo/report.md and $out/demo/report.html"
echo "campaign: $out/sweep/summary.md, $out/sweep/figures/, $out/sweep/results.parquet"
echo "results are in $out (wall time $(( $(date +%s) - started )) s)"
