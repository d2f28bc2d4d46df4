#!/usr/bin/env bash
# make stress-test: every test (unit and e2e) while stress-ng keeps more CPU workers busy than the
# machine has cores, ROUNDS times in a row. A test that passes alone but fails here waits on a
# clock instead of an event, or the code under it drops work when it is slow: both are defects.
#   tests/stress/run_under_load.sh BUILD_DIR [ROUNDS] [CPU_WORKERS] [TEST_REGEX]
# TEST_REGEX (ctest -R) narrows the run, e.g. to the tests that wait on sockets and processes
# (what .ci/run does: the whole suite under load takes about 20 minutes a round on 2 cores).
set -euo pipefail
build=${1:?usage: run_under_load.sh BUILD_DIR [ROUNDS] [CPU_WORKERS] [TEST_REGEX]}
rounds=${2:-2}
workers=${3:-4}
only=${4:-}
jobs=${JOBS:-2}
select=(-L 'unit|e2e')
[ -n "$only" ] && select+=(-R "$only")
if ! command -v stress-ng >/dev/null; then
  echo "make stress-test: stress-ng is not installed (make deps installs it)" >&2
  exit 2
fi
if [ ! -f "$build/CTestTestfile.cmake" ]; then
  echo "make stress-test: $build holds no built tests (run make build first)" >&2
  exit 2
fi
stress-ng --cpu "$workers" --timeout 0 --quiet &
load_pid=$!
trap 'kill "$load_pid" 2>/dev/null; wait "$load_pid" 2>/dev/null || true' EXIT
# The load is running before the first test starts: stress-ng forks its workers at once.
status=0
for round in $(seq 1 "$rounds"); do
  echo "make stress-test: round $round of $rounds, $workers CPU workers of stress-ng beside ctest -j$jobs" \
       "${only:+(tests matching $only) }(load $(cut -d' ' -f1 /proc/loadavg))"
  start=$(date +%s)
  if ! (cd "$build" && ctest --output-on-failure -j"$jobs" "${select[@]}"); then
    echo "make stress-test: round $round failed" >&2
    status=1
  fi
  echo "make stress-test: round $round took $(( $(date +%s) - start )) s (load $(cut -d' ' -f1 /proc/loadavg))"
done
exit $status
