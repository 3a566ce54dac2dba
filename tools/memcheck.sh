#!/usr/bin/env bash
# Memcheck of both FMU shared objects through both FMI versions: MEMCHECK_CYCLES (default
# 10000) instantiate / initialise / free cycles per FMU and version, with MEMCHECK_STEPS
# (2) steps + gets in every MEMCHECK_EVERY-th (100th) cycle, under valgrind
# --tool=memcheck --leak-check=full. Fails unless valgrind reports "definitely lost: 0
# bytes" (or no leak at all) and "ERROR SUMMARY: 0 errors" for every run. The two FMUs
# run in parallel, FMI 2.0 then FMI 3.0. Logs: target/memcheck/<fmu>-<version>.log.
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

run() { # fmu library version
    local t0=$SECONDS rc=0
    valgrind --tool=memcheck --leak-check=full --error-exitcode=1 --keep-debuginfo=yes \
        target/release/fmu-exercise "$1" "$2" "$CYCLES" "$STEPS" "$EVERY" "$3" >"$OUT/$1-$3.log" 2>&1 || rc=$?
    echo $((SECONDS - t0)) >"$OUT/$1-$3.time"
    echo $rc >"$OUT/$1-$3.rc"
}

start=$(date +%s)
for version in fmi2 fmi3; do
    run plant target/release/libfmu_plant.so $version & p1=$!
    run controller target/release/libfmu_controller.so $version & p2=$!
    wait $p1 $p2
done

fail=0
for run in plant-fmi2 controller-fmi2 plant-fmi3 controller-fmi3; do
    fmu=$run
    log="$OUT/$run.log"
    rc=$(cat "$OUT/$run.rc")
    errors=$(grep -E '== ERROR SUMMARY:' "$log" | tail -1 || true)
    lost=$(grep -E '== +definitely lost:' "$log" | tail -1 || true)
    noleak=$(grep -c 'All heap blocks were freed' "$log" || true)
    echo "memcheck $run ($(cat "$OUT/$run.time" 2>/dev/null || echo ?) s): $(grep '^fmu-exercise' "$log" || echo 'driver did not finish')"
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
echo "memcheck: ${CYCLES} cycles per FMU and FMI version, $(( $(date +%s) - start )) s in total"
exit $fail
