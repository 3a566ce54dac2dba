#!/usr/bin/env bash
# Memcheck of both FMU shared objects: MEMCHECK_CYCLES (default 10000) instantiate /
# setupExperiment / enter+exit initialisation / free cycles per FMU, with
# MEMCHECK_STEPS (2) doSteps + getReal in every MEMCHECK_EVERY-th (100th) cycle, under
# valgrind --tool=memcheck --leak-check=full. Fails unless valgrind reports
# "definitely lost: 0 bytes" (or no leak at all) and "ERROR SUMMARY: 0 errors" for both.
# The two FMUs run in parallel. Logs: target/memcheck/<fmu>.log.
set -euo pipefail
cd "$(dirname "$0")/.."

CARGO=${CARGO:-cargo}
CYCLES=${MEMCHECK_CYCLES:-10000}
STEPS=${MEMCHECK_STEPS:-2}
EVERY=${MEMCHECK_EVERY:-100}
OUT=target/memcheck

command -v valgrind >/dev/null || { echo "memcheck: valgrind is not installed" >&2; exit 1; }
"$CARGO" build --release --quiet --lib -p fmu-plant -p fmu-controller
"$CARGO" build --release --quiet -p fmu-exercise
mkdir -p "$OUT"

run() { # fmu library
    local t0=$SECONDS rc=0
    valgrind --tool=memcheck --leak-check=full --error-exitcode=1 --keep-debuginfo=yes \
        target/release/fmu-exercise "$1" "$2" "$CYCLES" "$STEPS" "$EVERY" >"$OUT/$1.log" 2>&1 || rc=$?
    echo $((SECONDS - t0)) >"$OUT/$1.time"
    return $rc
}

start=$(date +%s)
run plant target/release/libfmu_plant.so & p1=$!
run controller target/release/libfmu_controller.so & p2=$!
rc1=0; rc2=0
wait $p1 || rc1=$?
wait $p2 || rc2=$?

fail=0
for fmu in plant controller; do
    log="$OUT/$fmu.log"
    rc=$rc1; [ "$fmu" = controller ] && rc=$rc2
    errors=$(grep -E '== ERROR SUMMARY:' "$log" | tail -1 || true)
    lost=$(grep -E '== +definitely lost:' "$log" | tail -1 || true)
    noleak=$(grep -c 'All heap blocks were freed' "$log" || true)
    echo "memcheck $fmu ($(cat "$OUT/$fmu.time" 2>/dev/null || echo ?) s): $(grep '^fmu-exercise' "$log" || echo 'driver did not finish')"
    echo "    ${lost:-(no leak summary: all heap blocks freed)}"
    echo "    $errors"
    ok=1
    [ "$rc" -eq 0 ] || ok=0
    echo "$errors" | grep -q 'ERROR SUMMARY: 0 errors' || ok=0
    if [ -n "$lost" ]; then
        echo "$lost" | grep -qE 'definitely lost: 0 bytes' || ok=0
    elif [ "$noleak" -eq 0 ]; then
        ok=0
    fi
    grep -qE 'Invalid (read|write|free)' "$log" && ok=0
    if [ "$ok" -ne 1 ]; then
        echo "memcheck FAILED for $fmu (exit status $rc); valgrind's report:" >&2
        grep -E '^==[0-9]+==' "$log" | head -200 >&2
        tail -5 "$log" >&2
        fail=1
    fi
done
echo "memcheck: ${CYCLES} cycles per FMU, $(( $(date +%s) - start )) s in total"
exit $fail
