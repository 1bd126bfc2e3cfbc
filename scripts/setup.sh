#!/usr/bin/env bash
# One-time (idempotent) set-up for building and testing quadload on Debian 12.
# Installs the system packages the -sys crates need (and valgrind, for scripts/valgrind.sh) and
# a Python venv with the FMI checkers.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

need_pkgs=()
for pkg in cmake g++ pkg-config libclang-dev coinor-libipopt-dev zip unzip fonts-dejavu-core valgrind; do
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
echo "setup: done"
