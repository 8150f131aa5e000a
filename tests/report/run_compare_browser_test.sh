#!/usr/bin/env bash
# ctest: a comparison, its report, and the report opened in headless Chromium:
#   tests/report/run_compare_browser_test.sh TANDEM OUT_DIR TASK CONTROLLERS [compare args]...
# The page's table must equal compare.json's means; the screenshot lands in OUT_DIR/report.png.
set -euo pipefail
tandem=$1
out=$2
task=$3
controllers=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
"$tandem" compare "$task" --controllers "$controllers" --quiet --out "$out/compare" "$@" >/dev/null
"$tandem" report "$out/compare"
node "$here/browser_test.mjs" --html "$out/compare/report.html" --metrics "$out/compare/compare.json" \
  --trace-rows 0 --object none --out "$out"
