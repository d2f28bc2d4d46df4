#!/usr/bin/env bash
# icv-autolearn on random icv-sim scenes (issue 20): for each seed, a scene of 5 random objects
# (plain, striped, dotted, checked boxes, cylinders, balls) at 640x480, 30 frames; learn 3 detectors
# from frames 0 and 10, score each on the 28 other frames against the exact masks of the object its
# rough mask lies on (autolearn-quality). Prints a row per scene and the totals (docs/benchmarks.md).
# usage: tests/perf/run_autolearn_random.sh BUILD_DIR OUT_DIR [FIRST_SEED [COUNT]]   (200, 20)
# JOBS (2) scenes run at once, one evolution thread each (the result does not depend on it);
# AUTOLEARN_ARGS adds flags to icv-autolearn (e.g. --segmentation features); WITH_POSE=1 gives it the
# simulated head and torso encoders and the cameras' calibration, as on the robot; MAX_EVALS (8000)
# is the evolution budget of each object.
set -euo pipefail
build=$1
out=$2
first=${3:-200}
count=${4:-20}
bin=$(cd "$build/bin" && pwd)
mkdir -p "$out"
export bin out
export AUTOLEARN_ARGS=${AUTOLEARN_ARGS:-} WITH_POSE=${WITH_POSE:-0} MAX_EVALS=${MAX_EVALS:-8000}
one() {
  s=$1
  d="$out/seed-$s"
  rm -rf "$d" && mkdir -p "$d"
  "$bin/icv-sim" --objects 5 --frames 30 --seed "$s" --image-size 640x480 --threads 1 --out "$d/sim" --quiet >"$d/sim.log"
  pose=()
  if [ "$WITH_POSE" = 1 ]; then
    pose=(--encoders "datadumper:$d/sim/head,datadumper:$d/sim/torso" --calibration "$d/sim/icubEyes.ini")
  fi
  # shellcheck disable=SC2086
  "$bin/icv-autolearn" --left "datadumper:$d/sim/left" --right "datadumper:$d/sim/right" --frames 0,10 \
    --objects 3 --max-evals "$MAX_EVALS" --seed 1 --threads 1 --out "$d/learned" --quiet "${pose[@]}" $AUTOLEARN_ARGS
  "$bin/autolearn-quality" --sim "$d/sim" --learned "$d/learned" --first 0 --last 29 --json >"$d/scores.json"
}
export -f one
seq "$first" $((first + count - 1)) | xargs -P "${JOBS:-2}" -I{} bash -c 'one {}'
python3 - "$out" "$first" "$count" <<'PY'
import json, sys
out, first, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
print("| seed | objects in view | fixations | segmentations tried | chosen | detectors | unseen MCC (object) | good (>= 0.7) |")
print("|---|---|---|---|---|---|---|---|")
tot = dict(view=0, fix=0, tried=0, chosen=0, det=0, good=0, bad=0, good_objects=0)
for s in range(first, first + count):
    d = f"{out}/seed-{s}"
    summary = json.load(open(f"{d}/learned/summary.json"))
    scores = json.load(open(f"{d}/scores.json"))
    with open(f"{d}/sim/truth.jsonl") as f:
        frame0 = json.loads(f.readline())
    in_view = sum(1 for o in frame0["objects"] if o["left"]["visible_px"] >= 200)
    attempts = summary["attempts"]
    tried = sum(len(a.get("tried", [])) for a in attempts)
    chosen = sum(1 for a in attempts if a.get("segmentation"))
    good = {x["truth"] for x in scores if x["test_mcc"] >= 0.7 and x["truth"]}
    bad = sum(1 for x in scores if x["test_mcc"] < 0.3)
    mccs = ", ".join(f"{x['test_mcc']:.2f} ({x['truth'] or 'none'})" for x in scores) or "-"
    print(f"| {s} | {in_view} | {len(attempts)} | {tried} | {chosen} | {len(scores)} | {mccs} | {len(good)} |")
    for k, v in dict(view=in_view, fix=len(attempts), tried=tried, chosen=chosen, det=len(scores),
                     good=len(good), bad=bad).items():
        tot[k] += v
n = count
print(f"\nscenes {n}: {tot['det']} detectors ({tot['det']/n:.2f} a scene), good {tot['good']} "
      f"({tot['good']/n:.2f} a scene of 3 asked), kept with unseen MCC < 0.3: {tot['bad']}; "
      f"objects in view {tot['view']}, share with a good detector {tot['good']/max(1,tot['view']):.2f}; "
      f"fixations {tot['fix']}, segmentations tried {tot['tried']}, chosen {tot['chosen']}")
PY
