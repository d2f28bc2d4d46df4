#!/usr/bin/env bash
# A/B of two builds on the standard task: 20,000 evaluations of gl_gelatin_box at 320x240, one
# thread, seeds 1-3, interleaved (per round and seed: A, then B) so that the machine's drift falls
# on both alike. Prints evaluations a second per run and whether the two genomes are the same.
# Usage: tests/perf/ab_evolve.sh A_BUILD B_BUILD OUT_DIR [ROUNDS]   (from the project folder)
set -euo pipefail
a=$1
b=$2
out=$3
rounds=${4:-2}
manifest=datasets/vosvs-ycb-robot/gl_gelatin_box.json
if [ ! -d ../shared/datasets/vosvs-ycb-robot ]; then
  echo "ab_evolve: ../shared/datasets/vosvs-ycb-robot is absent; skipping" >&2
  exit 0
fi
mkdir -p "$out"
for round in $(seq 1 "$rounds"); do
  for seed in 1 2 3; do
    for side in A B; do
      build=$a
      [ "$side" = B ] && build=$b
      "$build/bin/cgpip-evolve" --dataset "$manifest" --max-evals 20000 --seed "$seed" --threads 1 --quiet \
        --out "$out/$side-$seed-$round.json" --stats "$out/$side-$seed-$round.stats.json"
    done
    python3 - "$out" "$seed" "$round" <<'PY'
import json, sys
out, seed, rnd = sys.argv[1:]
speed = {s: json.load(open(f"{out}/{s}-{seed}-{rnd}.stats.json"))["evaluations_per_second"] for s in "AB"}
nodes = {s: json.load(open(f"{out}/{s}-{seed}-{rnd}.json")).get("nodes") for s in "AB"}
print(f"seed {seed} round {rnd}: A {speed['A']:.0f}/s, B {speed['B']:.0f}/s, B/A {speed['B'] / speed['A']:.3f},"
      f" {'same genome' if nodes['A'] == nodes['B'] else 'different genomes'}")
PY
  done
done
