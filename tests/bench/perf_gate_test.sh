#!/usr/bin/env bash
# The performance gate's own test: on the periodic DMP driver, against a baseline made here
# (so it holds on any machine), the unchanged binary passes, the same binary doing 5 % more DMP
# steps (TANDEM_PERF_EXTRA_WORK_PERCENT=5) fails naming the driver and both counts, and a
# baseline from other versions compares nothing. Instruction counts, no wall-clock.
#   perf_gate_test.sh SOURCE_DIR BUILD_DIR OUTPUT_DIR
set -uo pipefail
source_dir=$1
build_dir=$2
out=$3
rm -rf "$out" && mkdir -p "$out"
gate=(bash "$source_dir/scripts/perf-gate.sh" --build "$build_dir" --baseline "$out/baseline.json"
  --only periodic_dmp)
failed=0
check() { # description, expected exit status, log file, pattern the log must hold
  local rc
  rc=$(cat "$3.rc")
  if [ "$rc" != "$2" ]; then
    echo "FAILED: $1: exit $rc, expected $2"; sed 's/^/  /' "$3"; failed=1
  elif ! grep -Eq "$4" "$3"; then
    echo "FAILED: $1: the output lacks /$4/"; sed 's/^/  /' "$3"; failed=1
  else
    echo "ok: $1"; sed 's/^/  /' "$3"
  fi
}
run() { # log, command...
  local log=$1
  shift
  "$@" >"$log" 2>&1
  echo $? >"$log.rc"
}

run "$out/update.log" "${gate[@]}" --update
check "--update writes a baseline" 0 "$out/update.log" "wrote .*baseline.json \(1 drivers"

run "$out/same.log" "${gate[@]}"
check "the unchanged build passes" 0 "$out/same.log" "ok +periodic_dmp .*passed|passed: 1 driver"

TANDEM_PERF_EXTRA_WORK_PERCENT=5 run "$out/slower.log" "${gate[@]}"
check "5 % more DMP steps fail the gate" 1 "$out/slower.log" \
  "FAIL periodic_dmp: [0-9]+ instructions, baseline [0-9]+ \(\+[0-9.]+ %, more than 3 % above\)"

sed 's/"compiler": "[^"]*"/"compiler": "some other compiler 1.0"/' "$out/baseline.json" \
  >"$out/other.json"
run "$out/other.log" bash "$source_dir/scripts/perf-gate.sh" --build "$build_dir" \
  --baseline "$out/other.json" --only periodic_dmp
check "other versions compare nothing" 0 "$out/other.log" \
  "versions differ.*comparing nothing"
TANDEM_PERF_EXTRA_WORK_PERCENT=5 run "$out/other_slower.log" bash \
  "$source_dir/scripts/perf-gate.sh" --build "$build_dir" --baseline "$out/other.json" \
  --only periodic_dmp
check "other versions do not fail even when slower" 0 "$out/other_slower.log" "comparing nothing"
exit "$failed"
