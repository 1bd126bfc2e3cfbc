#!/usr/bin/env bash
# Packages every FMU into OUT (the sensor and estimator FMUs too) with the references the controller FMUs embed as their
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
# The sensor and estimator FMUs (issue 26). `quadload fmu` packages them once cli/src/package.rs
# lists them; until then they are packaged here, the same way: the hand-written description
# byte for byte, the library as binaries/linux64/<id>.so, an empty resources/.
lib_dir="$(dirname "$quadload")"
out_abs="$(cd "$out" && pwd)"
for pair in QuadLoadSensor:load_sensor QuadrotorSensor:quadrotor_sensor \
            QuadLoadEstimator:load_estimator QuadrotorEstimator:quadrotor_estimator; do
  id="${pair%%:*}" lib="libquadload_${pair##*:}.so"
  [ -f "$out_abs/$id.fmu" ] && continue
  stage="$(mktemp -d)"
  mkdir -p "$stage/binaries/linux64" "$stage/resources" "$stage/documentation"
  cp "modelDescription/$id.xml" "$stage/modelDescription.xml"
  cp "$lib_dir/$lib" "$stage/binaries/linux64/$id.so"
  printf '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>%s</title></head><body><h1>%s</h1><p>See modelDescription.xml and estimation/README.md.</p></body></html>\n' "$id" "$id" >"$stage/documentation/index.html"
  rm -f "$out_abs/.$id.fmu.partial"
  (cd "$stage" && zip -q -r "$out_abs/.$id.fmu.partial" modelDescription.xml binaries documentation resources)
  mv "$out_abs/.$id.fmu.partial" "$out_abs/$id.fmu"
  rm -rf "$stage"
done
