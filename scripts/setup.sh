#!/usr/bin/env bash
# tandem set-up on a fresh Debian 12 machine: installs the Debian packages of
# scripts/debian-packages.txt, builds Release into build/, then runs one job:
#   scripts/setup.sh run    the main job, the task benchmark: `tandem bench --quick` (every task,
#                           every controller, the claims of tasks/claims/ checked; report in
#                           out/bench/bench.md and bench.json; exit 1 when a claim fails)
#   scripts/setup.sh test   every test through ctest
#   scripts/setup.sh build  set-up and build only
set -euo pipefail
cd "$(dirname "$0")/.."

job=${1:-run}
case "$job" in run | test | build) ;; *)
  echo "usage: scripts/setup.sh run|test|build" >&2
  exit 2
  ;;
esac

packages=$(grep -v '^\s*#' scripts/debian-packages.txt | grep -v '^\s*$' | tr '\n' ' ')
# node and npm from another distribution (they conflict with Debian's npm) are kept as they are.
if command -v node >/dev/null && command -v npm >/dev/null; then
  packages=$(tr ' ' '\n' <<<"$packages" | grep -vx -e nodejs -e npm | tr '\n' ' ')
fi
missing=$(dpkg-query -W -f='${Package} ${Status}\n' $packages 2>/dev/null |
  awk '$NF != "installed" {print $1}' || true)
# dpkg-query prints nothing for packages it has never heard of: compare counts too.
known=$(dpkg-query -W -f='${Package}\n' $packages 2>/dev/null | wc -l || true)
if [ -n "$missing" ] || [ "$known" -ne "$(echo $packages | wc -w)" ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update
  $sudo apt-get install -y --no-install-recommends $packages
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release
cmake --build --preset release -j "$jobs"

case "$job" in
  run)
    status=0
    build/tandem bench --quick --out out/bench || status=$?
    echo "bench report: $(pwd)/out/bench/bench.md (tables) and $(pwd)/out/bench/bench.json"
    exit "$status"
    ;;
  test) ctest --preset release -j "$jobs" ;;
  build) ;;
esac
