#!/usr/bin/env bash
# How long `make test` takes on a clean clone, quiet and under load, as CI runs it.
#
#   benchmarks/suite_time.sh [RUNS] [HOGS]     e.g. benchmarks/suite_time.sh 3 2
#
# Clones this repository's HEAD into a temporary folder with a copy of ../shared beside it
# (as CI lays it out), then runs `make test` RUNS times (default 1), each from a fresh clone,
# while HOGS CPU-bound processes (`yes > /dev/null`, default 0) run beside it. Prints one row
# per run: seconds, exit code, the pytest/vitest/node summary lines and the load average. Not
# part of `make reproduce` (it runs `make test` itself).
set -uo pipefail
RUNS="${1:-1}"
HOGS="${2:-0}"
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/remotehri-suite-XXXXXX)
hogs=()
cleanup() {
  for pid in "${hogs[@]}"; do kill "$pid" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
cp -r "$here/../shared" "$work/shared"
for _ in $(seq "$HOGS"); do
  yes > /dev/null &
  hogs+=($!)
done
printf '%-4s %-5s %8s %4s  %-16s  %s\n' run hogs seconds rc "load (1/5/15)" "summary"
for run in $(seq "$RUNS"); do
  rm -rf "$work/main"
  git clone -q "$here" "$work/main"
  log="$work/run-$run.log"
  began=$(date +%s%N)
  make -C "$work/main" test > "$log" 2>&1
  rc=$?
  ended=$(date +%s%N)
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  summary=$(grep -E '^[0-9]+ passed|Tests +[0-9]+ passed|^# (pass|fail) ' "$log" | tr '\n' ' ')
  printf '%-4s %-5s %8.1f %4s  %-16s  %s\n' "$run" "$HOGS" "$(awk "BEGIN { print ($ended - $began) / 1e9 }")" \
    "$rc" "$load" "$summary"
  if [ "$rc" != 0 ]; then
    echo "--- run $run failed; the end of its log:"
    tail -n 40 "$log"
  fi
done
