#!/usr/bin/env bash
# The performance gate: runs each fixed-work driver of bench/drivers/ under
# `valgrind --tool=callgrind` and compares its instruction count (Ir, the whole process) with
# bench/baseline/instructions.json.
#
#   bash scripts/perf-gate.sh [--update] [--build DIR] [--baseline FILE] [--only NAME[,NAME]...]
#
# A driver more than 3 % above its baseline fails the gate (exit 1), naming the driver and both
# counts; so does a driver that fails or has no baseline entry. Instruction counts repeat on the
# same binary and libraries, whatever else the machine does, but change with the compiler, the
# libraries and the CPU features they dispatch on: the baseline records those (the `perf_versions`
# driver prints them) and on a machine where any differs the gate says so and compares nothing
# (exit 0). --update runs the drivers and rewrites the baseline file (review it in the diff).
# --build names the Release build (default build/), --baseline another file, --only a subset.
# TANDEM_PERF_EXTRA_WORK_PERCENT=N makes the loop drivers do N % more kernel passes (the gate's
# own test uses it). Exit 2: bad usage, no valgrind, or drivers not built.
set -euo pipefail
cd "$(dirname "$0")/.."

readonly tolerance_percent=3

# name|executable in DIR/bench/drivers|arguments. Task episodes are shortened to a few
# simulated seconds with --set overrides so the whole gate stays at a few minutes on one core.
readonly drivers=(
  "periodic_dmp|drive_periodic_dmp|"
  "discrete_dmp|drive_discrete_dmp|"
  "ilwr|drive_ilwr|"
  "rls|drive_rls|"
  "rrrc|drive_rrrc|"
  "box_world|drive_box_world|"
  "fcl_distance|drive_fcl_distance|"
  "task_lwr_pair|drive_task_episode|lwr-pair coupled duration_s=1.5"
  "task_box_carry|drive_task_episode|box-carry ilc epochs=1 phase.reach_s=0.6 phase.close_s=0.3 phase.hold_s=0.2 phase.lift_s=0.4 phase.carry_s=0.5 phase.lower_s=0.4 phase.rest_s=0.2"
  "task_carpet_carry|drive_task_episode|carpet-carry ilc epochs=1 phase.reach_s=0.6 phase.close_s=0.3 phase.hold_s=0.2 phase.lift_s=0.4 phase.carry_s=3.8 phase.lower_s=0.5 phase.rest_s=0.2"
  "task_table_wipe|drive_task_episode|table-wipe diff periods=1 approach.speed_m_per_s=0.1"
  "task_chair_push|drive_task_episode|chair-push chair-control grasp.hands=right chair.speed_m_s=0.5 robot.speed_m_s=0.8 phase.reach_s=0.5 phase.settle_s=0 phase.release_s=0"
  "task_surface_follow|drive_task_episode|surface-follow rrilc cycles=1 path.settle_s=0.2 path.speed_m_per_s=0.3"
  "task_pot_stir|drive_task_episode|pot-stir rrrc cycles=2 period_s=1"
  "task_pedal_crank|drive_task_episode|pedal-crank fb+ff periods=2"
)

usage() {
  echo "usage: scripts/perf-gate.sh [--update] [--build DIR] [--baseline FILE] [--only NAME[,NAME]...]" >&2
  exit 2
}

update=0
build=build
baseline=bench/baseline/instructions.json
only=""
while [ "$#" -gt 0 ]; do
  case "$1" in
    --update) update=1 ;;
    --build) [ "$#" -ge 2 ] || usage; build=$2; shift ;;
    --baseline) [ "$#" -ge 2 ] || usage; baseline=$2; shift ;;
    --only) [ "$#" -ge 2 ] || usage; only=$2; shift ;;
    *) usage ;;
  esac
  shift
done

say() { echo "perf-gate: $*"; }

command -v valgrind >/dev/null || { say "valgrind is not installed (scripts/debian-packages.txt lists it)" >&2; exit 2; }
bin=$build/bench/drivers
[ -x "$bin/perf_versions" ] || { say "no drivers in $bin: build the release preset first" >&2; exit 2; }

selected=()
for entry in "${drivers[@]}"; do
  name=${entry%%|*}
  if [ -z "$only" ] || [[ ",$only," == *",$name,"* ]]; then selected+=("$entry"); fi
done
if [ -n "$only" ]; then
  for name in ${only//,/ }; do
    printf '%s\n' "${drivers[@]}" | grep -q "^$name|" ||
      { say "unknown driver '$name' (known: $(printf '%s\n' "${drivers[@]}" | cut -d'|' -f1 | paste -sd' '))" >&2; exit 2; }
  done
fi

# What the counts depend on, as "key value" lines.
versions() {
  "$bin/perf_versions"
  if command -v dpkg-query >/dev/null; then
    echo "bullet_package $(dpkg-query -W -f='${Version}' libbullet-dev 2>/dev/null || echo none)"
    echo "eigen_package $(dpkg-query -W -f='${Version}' libeigen3-dev 2>/dev/null || echo none)"
  fi
  echo "valgrind $(valgrind --version)"
}
here=$(versions | tr -s " ")

work=$(mktemp -d "${TMPDIR:-/tmp}/tandem-perf-gate.XXXXXX")
trap 'rm -rf "$work"' EXIT

# Instruction count of one driver run, or empty on failure (its log is then in $work/NAME.log).
count() {
  local name=$1 exe=$2 args=$3
  # shellcheck disable=SC2086  # the arguments are words of the table above
  if ! valgrind --tool=callgrind --callgrind-out-file="$work/$name.out" \
    "$bin/$exe" $args >"$work/$name.log" 2>&1; then
    return 0
  fi
  awk '$1 == "summary:" || $1 == "totals:" { print $2; exit }' "$work/$name.out"
}

# The baseline's "key value" version lines and its "name count" driver lines.
baseline_section() {
  awk -v section="$1" '
    $1 == "\"" section "\":" { inside = 1; next }
    inside && /^  }/ { exit }
    inside {
      line = $0
      sub(/^ *"/, "", line); sub(/,$/, "", line)
      key = line; sub(/".*/, "", key)
      value = line; sub(/^[^"]*": */, "", value); gsub(/^"|"$/, "", value)
      print key " " value
    }' "$2"
}

start_s=$(date +%s)

if [ "$update" -eq 0 ]; then
  [ -r "$baseline" ] || { say "no baseline $baseline: make one with --update" >&2; exit 2; }
  recorded=$(baseline_section versions "$baseline")
  if [ "$recorded" != "$here" ]; then
    say "this machine's versions differ from those of $baseline; comparing nothing:"
    { diff <(echo "$recorded") <(echo "$here") || true; } |
      sed -n 's/^< /  baseline: /p; s/^> /  here:     /p'
    exit 0
  fi
  base_counts=$(baseline_section drivers "$baseline")
fi

failures=0
results=()
for entry in "${selected[@]}"; do
  IFS='|' read -r name exe args <<<"$entry"
  t0=$(date +%s)
  ir=$(count "$name" "$exe" "$args")
  seconds=$(($(date +%s) - t0))
  if [ -z "$ir" ]; then
    say "FAIL $name: the driver failed under valgrind ($bin/$exe $args); its last lines:"
    tail -n 15 "$work/$name.log" | sed 's/^/  /'
    failures=$((failures + 1))
    continue
  fi
  results+=("$name $ir")
  if [ "$update" -eq 1 ]; then
    printf 'perf-gate: %-20s %14s instructions  (%d s)\n' "$name" "$ir" "$seconds"
    continue
  fi
  base=$(awk -v n="$name" '$1 == n { print $2 }' <<<"$base_counts")
  if [ -z "$base" ]; then
    say "FAIL $name: $ir instructions, no baseline entry in $baseline (add it with --update)"
    failures=$((failures + 1))
    continue
  fi
  verdict=$(awk -v ir="$ir" -v base="$base" -v tol="$tolerance_percent" 'BEGIN {
      change = 100.0 * (ir - base) / base
      printf "%s %+.2f", (change > tol ? "FAIL" : "ok"), change }')
  read -r status change <<<"$verdict"
  if [ "$status" = FAIL ]; then
    say "FAIL $name: $ir instructions, baseline $base ($change %, more than $tolerance_percent % above)"
    failures=$((failures + 1))
  else
    printf 'perf-gate: ok   %-20s %14s instructions, baseline %14s (%s %%, %d s)\n' \
      "$name" "$ir" "$base" "$change" "$seconds"
  fi
done

elapsed=$(($(date +%s) - start_s))
if [ "$update" -eq 1 ]; then
  if [ "$failures" -ne 0 ]; then
    say "$failures driver(s) failed; $baseline left as it was" >&2
    exit 1
  fi
  {
    echo "{"
    echo "  \"what\": \"instructions executed (callgrind Ir, whole process) of each fixed-work driver, scripts/perf-gate.sh\","
    echo "  \"tolerance_percent\": $tolerance_percent,"
    echo "  \"versions\": {"
    sed 's/\\/\\\\/g; s/"/\\"/g' <<<"$here" |
      awk '{ key = $1; $1 = ""; sub(/^ /, ""); lines[NR] = sprintf("    \"%s\": \"%s\"", key, $0) }
        END { for (i = 1; i <= NR; i++) print lines[i] (i < NR ? "," : "") }'
    echo "  },"
    echo "  \"drivers\": {"
    printf '%s\n' "${results[@]}" |
      awk '{ lines[NR] = sprintf("    \"%s\": %s", $1, $2) }
        END { for (i = 1; i <= NR; i++) print lines[i] (i < NR ? "," : "") }'
    echo "  }"
    echo "}"
  } >"$baseline.tmp"
  mv "$baseline.tmp" "$baseline"
  say "wrote $baseline (${#results[@]} drivers, $elapsed s)"
  exit 0
fi

if [ "$failures" -ne 0 ]; then
  say "FAILED: $failures of ${#selected[@]} driver(s) ($elapsed s)"
  exit 1
fi
say "passed: ${#selected[@]} driver(s) within $tolerance_percent % of $baseline ($elapsed s)"
