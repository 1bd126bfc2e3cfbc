#!/usr/bin/env bash
# One-time (idempotent) set-up for building and testing quadload on Debian 12.
# Installs the system packages the -sys crates need (and valgrind, for scripts/valgrind.sh) and
# a Python venv with the FMI checkers.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

need_pkgs=()
# chromium: the browser the viewer's tests (tests/python/test_viewer.py) drive headless.
for pkg in cmake g++ pkg-config libclang-dev coinor-libipopt-dev zip unzip fonts-dejavu-core valgrind chromium; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need_pkgs+=("$pkg")
done
if [ ${#need_pkgs[@]} -gt 0 ]; then
  echo "setup: installing system packages: ${need_pkgs[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_pkgs[@]}" >/dev/null
fi

venv="$root/.venv"
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating Python venv in .venv"
  python3 -m venv "$venv"
fi
# Reinstall whenever scripts/requirements.txt changes.
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$root/scripts/requirements.txt" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing Python packages from scripts/requirements.txt (fmpy, fmu-manipulation-toolbox, scipy, ...)"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$root/scripts/requirements.txt"
  echo "$want" > "$stamp"
fi
# The quadload Python package (python/: PyO3 bindings built with maturin), installed into the
# venv with the FMU libraries it packages (quadload.build_fmus works from the wheel alone).
# Cargo rebuilds only what changed, so this is quick after the first time.
target="${CARGO_TARGET_DIR:-$root/target}"
echo "setup: building the quadload Python package (cargo build --release, maturin)"
cargo build --release --workspace --quiet
libs="$root/python/quadload/_fmu_libs"
rm -rf "$libs" && mkdir -p "$libs"
for lib in plant quadrotor lqr mpc quadrotor_lqr quadrotor_mpc \
           load_sensor quadrotor_sensor load_estimator quadrotor_estimator; do
  cp "$target/release/libquadload_$lib.so" "$libs/"
done
rm -f "$target"/wheels/quadload-*.whl
maturin_log="$(mktemp)"
if ! (cd "$root/python" && "$venv/bin/maturin" build --release --compatibility linux \
      --out "$target/wheels") >"$maturin_log" 2>&1; then
  cat "$maturin_log"; rm -f "$maturin_log"
  echo "setup: maturin could not build the quadload Python package" >&2
  exit 1
fi
rm -f "$maturin_log"
"$venv/bin/pip" install -q --disable-pip-version-check --force-reinstall --no-deps \
  "$target"/wheels/quadload-*.whl
echo "setup: done"
