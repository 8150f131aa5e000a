#!/usr/bin/env bash
# ctest: a run, its report, and the report opened in headless Chromium by browser_test.mjs:
#   tests/report/run_browser_test.sh TANDEM OUT_DIR TASK OBJECT [--set name=value]...
# OBJECT is a recorded object that must move in the replay, or `none` for a run without a
# recording (an analytic plant). The screenshot lands in OUT_DIR/report.png.
set -euo pipefail
tandem=$1
out=$2
task=$3
object=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
record=--record
[ "$object" != none ] || record=
"$tandem" run "$task" $record --quiet --out "$out/run" "$@"
"$tandem" report "$out/run"
rows=$(($(wc -l <"$out/run/trace.csv") - 1))
node "$here/browser_test.mjs" --html "$out/run/report.html" --metrics "$out/run/metrics.json" \
  --trace-rows "$rows" --object "$object" --out "$out"
