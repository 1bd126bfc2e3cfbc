#!/usr/bin/env bash
# All of quadload's tests, from a fresh clone: set-up, formatting and lint gates, the Rust
# test suites (unit, integration through the real FMU libraries, the fmi crate) and the
# Python conformance suites (fmpy validate, fmutool -check, physics against scipy), and
# valgrind over each FMU (scripts/valgrind.sh).
#
#   bash scripts/test.sh           # everything (the README's test command, and CI's)
#   bash scripts/test.sh --quick   # the inner loop: fmt, clippy and the fast Rust tests of
#                                  # every crate (those of scripts/slow-tests.txt skipped); no
#                                  # set-up, Python or valgrind; for a machine set up once
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
started=$(date +%s)
stage() { printf '\n== %s (at %d s)\n' "$*" "$(( $(date +%s) - started ))"; }

quick=0
case "${1:-}" in
  "") ;;
  --quick) quick=1 ;;
  *) echo "usage: bash scripts/test.sh [--quick]" >&2; exit 2 ;;
esac

if [ "$quick" -eq 0 ]; then
  stage "set-up"
  bash scripts/setup.sh
fi

stage "cargo fmt --check"
cargo fmt --all -- --check

stage "cargo clippy --all-targets -D warnings"
cargo clippy --workspace --all-targets --quiet -- -D warnings

stage "build (release) and package the FMUs"
cargo build --release --workspace --quiet
fmu_dir="$root/target/fmus"
# The controller FMUs embed their vehicle's reference (scripts/package-fmus.sh).
bash scripts/package-fmus.sh "$fmu_dir"
export QUADLOAD_FMU_DIR="$fmu_dir"

log="$(mktemp)"
trap 'rm -f "$log"' EXIT

# The quick tier skips the slow tests, each named once in scripts/slow-tests.txt with its
# measured time; the full suite runs every test.
test_args=()
if [ "$quick" -eq 1 ]; then
  while read -r name _; do
    test_args+=(--skip "$name")
  done < <(grep -Ev '^[[:space:]]*(#|$)' scripts/slow-tests.txt)
  stage "Rust tests, the fast ones ($(( ${#test_args[@]} / 2 )) slow tests skipped)"
  test_args=(--quiet -- --exact "${test_args[@]}")
else
  stage "Rust tests"
fi
set +e
cargo test --release --workspace --no-fail-fast "${test_args[@]}" 2>&1 | tee "$log"
rust_status=${PIPESTATUS[0]}
set -e
passed=$(awk '/^test result:/ { for (i = 1; i < NF; i++) if ($(i+1) ~ /^passed/) s += $i } END { print s + 0 }' "$log")
failed=$(awk '/^test result:/ { for (i = 1; i < NF; i++) if ($(i+1) ~ /^failed/) s += $i } END { print s + 0 }' "$log")

if [ "$quick" -eq 1 ]; then
  echo
  echo "quick: Rust: ${passed} passed, ${failed} failed ($(( $(date +%s) - started )) s; every test: bash scripts/test.sh)"
  exit "$rust_status"
fi

stage "Python tests (fmpy, fmutool, scipy; the quadload package, dask)"
set +e
.venv/bin/python -m pytest -p no:cacheprovider -q tests/python python/tests 2>&1 | tee -a "$log"
py_status=${PIPESTATUS[0]}
set -e

stage "valgrind over each FMU (scripts/valgrind.sh)"
set +e
bash scripts/valgrind.sh
vg_status=$?
set -e

py_passed=$(grep -Eo '[0-9]+ passed' "$log" | tail -n 1 | grep -Eo '[0-9]+' || echo 0)
py_failed=$(grep -Eo '[0-9]+ failed' "$log" | tail -n 1 | grep -Eo '[0-9]+' || echo 0)
[ "$py_status" -ne 0 ] || py_failed=0
echo
vg_result=$([ "$vg_status" -eq 0 ] && echo clean || echo FAILED)
echo "Rust: ${passed:-0} passed, ${failed:-0} failed; Python: ${py_passed} passed, ${py_failed} failed; valgrind: ${vg_result} ($(( $(date +%s) - started )) s)"
echo "tests: $(( ${passed:-0} + py_passed )) passed, $(( ${failed:-0} + py_failed )) failed"
[ "$rust_status" -eq 0 ] && [ "$py_status" -eq 0 ] && [ "$vg_status" -eq 0 ]
