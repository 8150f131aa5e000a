#!/usr/bin/env bash
# ctest: a small bench, its report, and the report opened in headless Chromium:
#   tests/report/run_bench_browser_test.sh TANDEM OUT_DIR [bench args]...
# The page's tables must equal bench.json (means, intervals, claims) and its learning curves
# the runs' cycles; a bench whose claims fail (exit 1) is still reported. The screenshot lands
# in OUT_DIR/report.png.
set -euo pipefail
tandem=$1
out=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
status=0
"$tandem" bench "$@" --quiet --out "$out/bench" >/dev/null 2>"$out/bench.err" || status=$?
if [ "$status" -ne 0 ] && [ "$status" -ne 1 ]; then
  cat "$out/bench.err" >&2
  exit "$status"
fi
"$tandem" report "$out/bench"
node "$here/browser_test.mjs" --html "$out/bench/report.html" --metrics "$out/bench/bench.json" \
  --trace-rows 0 --object none --out "$out"
