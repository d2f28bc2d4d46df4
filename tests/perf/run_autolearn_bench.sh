#!/bin/sh
# icv-autolearn on the simulated table scene: learn from frames 0 and 10 of a 21-frame recording
# (no human mask), then score each detector on the 19 other frames against the exact masks.
# usage: tests/perf/run_autolearn_bench.sh BUILD_DIR OUT_DIR
# MAX_EVALS (4000) is the evolution budget of each object, SEED (1) the search seed; AUTOLEARN_ARGS
# adds flags to icv-autolearn.
set -eu
build=$1
out=$2
bin="$build/bin"
rm -rf "$out/autolearn-sim" "$out/autolearn"
"$bin/icv-sim" --scene datasets/sim/scenes/autolearn-table.json --frames 21 --seed 1 --out "$out/autolearn-sim" --quiet
/usr/bin/time -f "icv-autolearn: %e s wall, %M kB peak" "$bin/icv-autolearn" \
  --left "datadumper:$out/autolearn-sim/left" --right "datadumper:$out/autolearn-sim/right" \
  --frames 0,10 --objects 3 --max-evals "${MAX_EVALS:-4000}" --seed "${SEED:-1}" --out "$out/autolearn" --quiet \
  ${AUTOLEARN_ARGS:-}
"$bin/autolearn-quality" --sim "$out/autolearn-sim" --learned "$out/autolearn" --first 0 --last 20
