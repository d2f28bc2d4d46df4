#!/usr/bin/env bash
# A/B of two builds on the runtime benchmark's four filters (run_icv_run_perf.sh's: seed 1, 4,000
# evaluations, pruned), the same genomes for both: evolved once by build A, then emitted, compiled
# and run by each build's cgpip-emit and icv-run on the 300-frame 640x480 stereo stream, one
# thread, ROUNDS interleaved rounds. Prints frames a second and each filter's mean ms a run (one
# eye), and whether the two builds' detection lines are equal (timings aside).
# Usage: tests/perf/ab_emitted.sh A_BUILD B_BUILD OUT_DIR [ROUNDS]   (from the project folder)
set -euo pipefail
a=$1
b=$2
work=$3
rounds=${4:-3}
stream=../shared/datasets/icub-camera-fingers-sample/Left_Camera_Stream_1-30
if [ ! -d "$stream" ]; then
  echo "ab_emitted: $stream is absent; skipping" >&2
  exit 0
fi
objects=(gl_gelatin_box mg_mug sg_sugar_box pr_pringles_chips_can)
rm -rf "$work"
mkdir -p "$work/left" "$work/right"
mapfile -t files < <(ls "$stream"/*.jpg | sort)
for ((i = 0; i < 300; i++)); do
  ln -s "$(realpath "${files[i % 30]}")" "$(printf '%s/left/%06d.jpg' "$work" "$i")"
  ln -s "$(realpath "${files[(i + 1) % 30]}")" "$(printf '%s/right/%06d.jpg' "$work" "$i")"
done
for object in "${objects[@]}"; do
  "$a/bin/cgpip-evolve" --dataset "datasets/vosvs-ycb-robot/$object.json" --max-evals 4000 --seed 1 --threads 2 \
    --quiet --out "$work/$object.json"
  "$a/bin/cgpip-prune" "$work/$object.json" --dataset "datasets/vosvs-ycb-robot/$object.json" \
    --out "$work/$object.pruned.json" >/dev/null 2>&1
done
run() {  # SIDE BUILD ARGS...: icv-run with that build's emitted filters
  local side=$1 build=$2
  shift 2
  local filters=()
  for object in "${objects[@]}"; do
    local class
    class=$(echo "$object" | sed -E 's/(^|_)([a-z])/\U\2/g')
    filters+=(--filter "$object=$work/emitted-$side/$class.cpp")
  done
  "$build/bin/icv-run" "${filters[@]}" --cache "$work/cache-$side" --left "dir:$work/left" \
    --right "dir:$work/right" --pair index "$@"
}
for side in A B; do
  build=$a
  [ "$side" = B ] && build=$b
  for object in "${objects[@]}"; do
    class=$(echo "$object" | sed -E 's/(^|_)([a-z])/\U\2/g')
    "$build/bin/cgpip-emit" "$work/$object.pruned.json" --name "$class" --out "$work/emitted-$side" >/dev/null 2>&1
  done
  run "$side" "$build" --compile-only >/dev/null
  run "$side" "$build" --threads 2 --detections "$work/detections-$side.jsonl" --quiet
done
for round in $(seq 1 "$rounds"); do
  for side in A B; do
    build=$a
    [ "$side" = B ] && build=$b
    run "$side" "$build" --threads 1 --detections /dev/null --stats "$work/stats-$side-$round.json" --quiet
    python3 - "$work/stats-$side-$round.json" "$side" "$round" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]} round {sys.argv[3]}: {s['fps']:.1f} frames/s, " +
      ", ".join(f"{n} {t['mean_ms']:.3f} ms" for n, t in s['filters'].items()))
PY
  done
done
python3 - "$work" <<'PY'
import json, sys
def lines(side):
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k != "ms" and not k.endswith("_ms")}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x
    return [strip(json.loads(l)) for l in open(f"{sys.argv[1]}/detections-{side}.jsonl")]
print("detections", "equal" if lines("A") == lines("B") else "DIFFERENT")
PY
