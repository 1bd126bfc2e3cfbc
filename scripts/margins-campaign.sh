#!/usr/bin/env bash
# The margins' price and worth (issue 27): the plan of a sweep file's scenario made under
# FACTOR times the margins the envelope rule picks (quadload plan --envelope E
# --margin-scale FACTOR; factor 0 is the minimum-time plan), each flown by the sweep file's
# campaign, then one table and the Pareto figure (final time against campaign success).
#
#   bash scripts/margins-campaign.sh SWEEP.toml 'gust=0.2,noise=1' OUT [FACTOR...]
#
# Defaults: factors 0 0.5 1 1.5. Writes OUT/x<FACTOR>/plan/ (the plan), OUT/x<FACTOR>/sweep/
# (the sweep's tables), OUT/pareto.csv, OUT/pareto.md and OUT/pareto.svg. The sweep file is
# copied with `reference = ` pointing at the plan, so it flies exactly that plan; its
# `estimation` list is kept unless ESTIMATION is set (e.g. ESTIMATION='["estimate"]').
# A factor whose plan is refused is a row of the table with its reason and no campaign.
# THREADS (default: every core) is passed to quadload sweep.
set -euo pipefail
sweep=$(realpath "$1"); envelope=$2; out=$3; shift 3
factors=("$@"); [ ${#factors[@]} -gt 0 ] || factors=(0 0.5 1 1.5)
root=$(cd "$(dirname "$0")/.." && pwd)
quadload=${QUADLOAD:-$root/target/release/quadload}
mkdir -p "$out"; out=$(realpath "$out")
scenario=$(python3 - "$sweep" <<'PY'
import os, sys, tomllib
path = sys.argv[1]
with open(path, "rb") as f:
    print(os.path.normpath(os.path.join(os.path.dirname(path), tomllib.load(f)["scenario"])))
PY
)
for factor in "${factors[@]}"; do
    dir=$out/x$factor
    mkdir -p "$dir"
    if ! QUADLOAD_PLAN_BUDGET=0 "$quadload" plan "$scenario" --out "$dir/plan" -q \
        --envelope "$envelope" --margin-scale "$factor" >"$dir/plan.log" 2>&1; then
        echo "x$factor: plan refused ($(tail -c 300 "$dir/plan.log"))"
        continue
    fi
    python3 - "$sweep" "$scenario" "$dir/plan/reference.csv" "$dir/sweep.toml" "${ESTIMATION:-}" <<'PY'
import re, sys
sweep, scenario, reference, target, estimation = sys.argv[1:]
text = open(sweep).read()
text = re.sub(r'(?m)^scenario\s*=.*$', f'scenario = "{scenario}"\nreference = "{reference}"', text, count=1)
text = re.sub(r'(?m)^reference\s*=.*\n(?=reference)', '', text)
if estimation:
    text = re.sub(r'(?m)^estimation\s*=.*$', f'estimation = {estimation}', text, count=1)
open(target, "w").write(text)
PY
    echo "x$factor: flying $(grep -c . "$dir/plan/reference.csv") reference rows"
    "$quadload" sweep "$dir/sweep.toml" --out "$dir/sweep" --quiet ${THREADS:+--threads $THREADS}
done
python3 "$root/scripts/margins-pareto.py" "$out" "$envelope" "${factors[@]}"
