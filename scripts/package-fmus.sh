#!/usr/bin/env bash
# Packages every FMU into OUT (`quadload fmu`: the sensor and estimator FMUs too) with the references the controller FMUs embed as their
# defaults: the window scenario's plan for the load vehicle's (LqrTracker, MpcTracker), and a
# plain quadrotor's reference for QuadrotorLqr and QuadrotorMpc (the pilot of
# quadload_control::pilot, control/examples/pilot_reference.rs). The one packaging of
# scripts/test.sh, scripts/valgrind.sh and the tests' own build (tests/src/lib.rs), so the
# FMUs under test are the same whichever packaged them. Expects the release build.
#
#   bash scripts/package-fmus.sh OUT [WORK]   # WORK holds the references (default: target)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:?usage: package-fmus.sh OUT [WORK]}"
work="${2:-$root/target}"
# The release build's binary (and the FMU libraries next to it), wherever cargo puts it.
quadload="${CARGO_TARGET_DIR:-target}/release/quadload"
"$quadload" plan scenarios/window.toml --out "$work/plan-window" --quiet >/dev/null
cargo run --release --quiet -p quadload-control --example pilot_reference -- \
  "$work/pilot-quadrotor/reference.csv"
"$quadload" fmu --out "$out" --reference "$work/plan-window/reference.csv" \
  --reference "$work/pilot-quadrotor/reference.csv" >/dev/null
