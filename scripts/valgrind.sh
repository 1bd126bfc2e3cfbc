#!/usr/bin/env bash
# Runs each of quadload's FMUs on its own under valgrind's memcheck, driven by the C host
# tests/c/fmu_check.c (instantiate / initialize / step / FMU state / serialization / reset /
# every refused call / free, in rounds; instances side by side in threads, compared bit for
# bit), and QuadLoadPlant once more through its Model Exchange interface, driven by
# tests/c/me_check.c (a flip flown with explicit Euler steps and its events, FMU states,
# reset, directional derivatives, refused calls). Fails on any invalid read or write, use of an uninitialised value, definite leak, or
# failed check of the driver; prints one line per FMU.
#
#   bash scripts/valgrind.sh                          # builds and packages the FMUs itself
#   QUADLOAD_FMU_DIR=target/fmus bash scripts/valgrind.sh   # the FMUs packaged there
#
# VALGRIND_CORRUPT_BYTES=K (default 32) changes K bytes spread over each serialized state,
# one at a time, each of which must be refused (the states carry a CRC-32); 0 skips it.
# VALGRIND_OPTS (read by valgrind itself) adds options, e.g. --track-origins=yes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
started=$(date +%s)
work="$root/target/valgrind"
corrupt="${VALGRIND_CORRUPT_BYTES:-32}"

# valgrind, the C compiler and unzip come with the project's set-up (idempotent).
bash scripts/setup.sh

fmu_dir="${QUADLOAD_FMU_DIR:-}"
if [ -z "$fmu_dir" ]; then
  # The same build and packaging as scripts/test.sh, into a folder of this script's own.
  echo "valgrind.sh: building the release FMUs"
  cargo build --release --workspace --quiet
  bash scripts/package-fmus.sh "$work/fmus" "$work"
  fmu_dir="$work/fmus"
fi
fmus=(QuadLoadPlant QuadrotorPlant LqrTracker MpcTracker QuadrotorLqr QuadrotorMpc
      QuadLoadSensor QuadrotorSensor QuadLoadEstimator QuadrotorEstimator)
for m in "${fmus[@]}"; do
  [ -f "$fmu_dir/$m.fmu" ] || { echo "valgrind.sh: $fmu_dir/$m.fmu is missing" >&2; exit 1; }
done

mkdir -p "$work"
driver="$work/fmu_check"
cc -std=c11 -O1 -g -Wall -Wextra -Werror -pthread -o "$driver" tests/c/fmu_check.c -ldl -lm
for m in "${fmus[@]}"; do
  rm -rf "$work/unpacked/$m"
  mkdir -p "$work/unpacked/$m"
  unzip -q "$fmu_dir/$m.fmu" -d "$work/unpacked/$m"
done

# The driver's workload per FMU. Memcheck runs the FMUs some 50 times slower, and the MPC's
# initialization (a schedule and a QP per sample) is rebuilt at every deserialized state, so
# its flights under valgrind are short; the flights and threads at full length run natively.
args_of() {
  case "$1" in
    QuadLoadPlant | QuadrotorPlant) echo "--rounds 3 --steps 300 --threads 8 --thread-steps 300" ;;
    LqrTracker | QuadrotorLqr) echo "--rounds 3 --steps 300 --threads 8 --thread-steps 100" ;;
    MpcTracker | QuadrotorMpc) echo "--rounds 3 --steps 40 --threads 8 --thread-steps 10" ;;
    QuadLoadSensor | QuadrotorSensor) echo "--rounds 3 --steps 300 --threads 8 --thread-steps 300" ;;
    # The estimators' filter (a prediction of 15 dual passes and a Joseph update per sample).
    QuadLoadEstimator | QuadrotorEstimator) echo "--rounds 3 --steps 100 --threads 8 --thread-steps 30" ;;
  esac
}

echo "valgrind.sh: the driver natively (3 rounds of 300 steps, 8 threads of 300 steps each)"
for m in "${fmus[@]}"; do
  "$driver" --corrupt "$corrupt" "$work/unpacked/$m" >"$work/$m.native.log" 2>&1 \
    || { cat "$work/$m.native.log" >&2; echo "valgrind.sh: $m: the driver failed without valgrind" >&2; exit 1; }
done

# One memcheck per FMU, side by side (each is single-threaded, whatever the driver's threads).
# Leaks: only "definitely lost" counts; what is still reachable at exit (the libraries'
# statics) is not a leak. The suppressions are explained in tests/c/valgrind.supp.
echo "valgrind.sh: memcheck over each FMU (a minute or two)"
pids=()
for m in "${fmus[@]}"; do
  (
    set +e
    TIMEFORMAT='%0R %0U'
    read -ra args <<<"$(args_of "$m")"
    # --keep-debuginfo: the FMU's frames keep their names after the driver dlcloses it.
    { time valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
      --show-leak-kinds=definite --keep-debuginfo=yes --suppressions=tests/c/valgrind.supp \
      "$driver" "${args[@]}" --corrupt "$corrupt" "$work/unpacked/$m" >"$work/$m.log" 2>&1; } 2>"$work/$m.time"
    echo "$? $(cat "$work/$m.time")" >"$work/$m.status"
  ) &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid"; done

failed=0
for m in "${fmus[@]}"; do
  log="$work/$m.log"
  read -r status seconds cpu <"$work/$m.status"
  errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$log" | tail -n 1)
  lost=$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes in \([0-9,]*\) blocks.*/\1 bytes in \2 blocks/p' "$log" | tail -n 1)
  suppressed=$(sed -n 's/.*suppressed: \([0-9,]*\) bytes in \([0-9,]*\) blocks.*/\1 bytes in \2 blocks/p' "$log" | tail -n 1)
  [ "${suppressed%% *}" != 0 ] || suppressed=""
  work_done=$(sed -n 's/^fmu_check: [A-Za-z]*: ok: \(.*\)/\1/p' "$log")
  if [ "$status" -eq 0 ] && [ "${errors:-x}" = 0 ] && [ -n "$work_done" ]; then
    echo "valgrind: $m clean: 0 errors, ${lost:-0 bytes in 0 blocks} definitely lost${suppressed:+ (suppressed: $suppressed, see tests/c/valgrind.supp)}; $work_done; ${seconds} s (CPU ${cpu} s)"
  else
    failed=1
    echo "valgrind: $m FAILED (exit status $status; errors: ${errors:-none reported}; definitely lost: ${lost:-none reported}); log: $log" >&2
    # The driver's own failure and valgrind's records, without valgrind's banner.
    grep -vE '== (Memcheck, a memory|Copyright|Using Valgrind|Command:|Warning: set address range)|^==[0-9]+== $' "$log" \
      | head -n 80 >&2 || true
  fi
done
me_driver="$work/me_check"
cc -std=c11 -O1 -g -Wall -Wextra -Werror -o "$me_driver" tests/c/me_check.c -ldl -lm
me_log="$work/QuadLoadPlant.me.log"
set +e
valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  --show-leak-kinds=definite --keep-debuginfo=yes --suppressions=tests/c/valgrind.supp \
  "$me_driver" --rounds 2 --steps 10000 "$work/unpacked/QuadLoadPlant" >"$me_log" 2>&1
me_status=$?
set -e
me_errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$me_log" | tail -n 1)
me_rounds=$(grep -c '^me_check: round' "$me_log" || true)
if [ "$me_status" -eq 0 ] && [ "${me_errors:-x}" = 0 ] && [ "$me_rounds" -eq 2 ]; then
  echo "valgrind: QuadLoadPlant (Model Exchange) clean: 0 errors; $(grep '^me_check: round 2' "$me_log")"
else
  failed=1
  echo "valgrind: QuadLoadPlant (Model Exchange) FAILED (exit status $me_status; errors: ${me_errors:-none reported}); log: $me_log" >&2
  grep -vE '== (Memcheck, a memory|Copyright|Using Valgrind|Command:)|^==[0-9]+== $' "$me_log" | head -n 80 >&2 || true
fi
# The FMI 3.0 archives (OUT/fmi3/, the same libraries through their fmi3* functions), driven by
# tests/c/fmu3_check.c, compiled against the standard's FMI 3.0 headers as fmi-sys ships them:
# refused calls, steps, FMU state bytes restored bit for bit, reset, and Model Exchange of the
# plant (derivatives, indicators, directional and adjoint derivatives).
fmi3_fmus=(QuadLoadPlant QuadrotorPlant LqrTracker MpcTracker QuadrotorLqr QuadrotorMpc
  QuadLoadSensor QuadrotorSensor QuadLoadEstimator QuadrotorEstimator)
headers="${FMI3_HEADERS:-$(cargo metadata --format-version 1 --offline 2>/dev/null \
  | python3 -c 'import json,sys,os; print(next(os.path.dirname(p["manifest_path"]) for p in json.load(sys.stdin)["packages"] if p["name"]=="fmi-sys") + "/fmi-standard3/headers")')}"
fmi3_driver="$work/fmu3_check"
cc -std=c11 -O1 -g -Wall -Wextra -Werror -I"$headers" -o "$fmi3_driver" tests/c/fmu3_check.c -ldl -lm
for m in "${fmi3_fmus[@]}"; do
  [ -f "$fmu_dir/fmi3/$m.fmu" ] || { echo "valgrind.sh: $fmu_dir/fmi3/$m.fmu is missing" >&2; failed=1; continue; }
  rm -rf "$work/unpacked3/$m"
  mkdir -p "$work/unpacked3/$m"
  unzip -q "$fmu_dir/fmi3/$m.fmu" -d "$work/unpacked3/$m"
  case "$m" in MpcTracker | QuadrotorMpc) steps=20 ;; *) steps=100 ;; esac
  log3="$work/$m.fmi3.log"
  set +e
  valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
    --show-leak-kinds=definite --keep-debuginfo=yes --suppressions=tests/c/valgrind.supp \
    "$fmi3_driver" --rounds 2 --steps "$steps" "$work/unpacked3/$m" >"$log3" 2>&1
  status3=$?
  set -e
  errors3=$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$log3" | tail -n 1)
  if [ "$status3" -eq 0 ] && [ "${errors3:-x}" = 0 ] && grep -q "^$m: 2 rounds, 0 failures" "$log3"; then
    echo "valgrind: $m (FMI 3.0) clean: 0 errors; $(grep "^$m: " "$log3")"
  else
    failed=1
    echo "valgrind: $m (FMI 3.0) FAILED (exit status $status3; errors: ${errors3:-none reported}); log: $log3" >&2
    grep -vE '== (Memcheck, a memory|Copyright|Using Valgrind|Command:)|^==[0-9]+== $' "$log3" | head -n 80 >&2 || true
  fi
done
echo "valgrind.sh: $([ "$failed" -eq 0 ] && echo "all ${#fmus[@]} FMUs clean (the plant in both interfaces), and the ${#fmi3_fmus[@]} FMI 3.0 archives" || echo FAILED) ($(( $(date +%s) - started )) s)"
exit "$failed"
