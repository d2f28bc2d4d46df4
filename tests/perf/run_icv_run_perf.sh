#!/usr/bin/env bash
# icv-run throughput and latency: four evolved filters (emitted C++, compiled by icv-run) on a
# 640x480 stereo stream of real iCub frames, as fast as possible and paced at 30 frames a second.
# Usage: run_icv_run_perf.sh BUILD OUT_DIR [FRAMES]
set -euo pipefail
build=$1
out=$2
frames=${3:-300}
bin="$build/bin"
stream=../shared/datasets/icub-camera-fingers-sample/Left_Camera_Stream_1-30
if [ ! -d "$stream" ]; then
  echo "icv-run bench: $stream is absent; skipping" >&2
  exit 0
fi
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Four filters for four objects of the standard set (seed 1, 4,000 evaluations each), pruned and
# emitted as C++: what a user deploys.
filters=()
for object in gl_gelatin_box mg_mug sg_sugar_box pr_pringles_chips_can; do
  "$bin/cgpip-evolve" --dataset "datasets/vosvs-ycb-robot/$object.json" --max-evals 4000 --seed 1 --threads 2 \
    --quiet --out "$work/$object.json"
  "$bin/cgpip-prune" "$work/$object.json" --dataset "datasets/vosvs-ycb-robot/$object.json" --out "$work/$object.pruned.json" >/dev/null
  class=$(echo "$object" | sed -E 's/(^|_)([a-z])/\U\2/g')
  "$bin/cgpip-emit" "$work/$object.pruned.json" --name "$class" --out "$work/emitted" >/dev/null 2>&1
  filters+=(--filter "$object=$work/emitted/$class.cpp")
done

# A stereo stream of real 640x480 iCub frames: the 30-frame stream repeated, the right eye one
# frame behind the left (links in a temporary folder; nothing is copied).
mkdir -p "$work/left" "$work/right"
mapfile -t files < <(ls "$stream"/*.jpg | sort)
for ((i = 0; i < frames; i++)); do
  ln -s "$(realpath "${files[i % 30]}")" "$(printf '%s/left/%06d.jpg' "$work" "$i")"
  ln -s "$(realpath "${files[(i + 1) % 30]}")" "$(printf '%s/right/%06d.jpg' "$work" "$i")"
done
common=("${filters[@]}" --cache "$work/cache" --left "dir:$work/left" --right "dir:$work/right" --pair index)
"$bin/icv-run" "${common[@]}" --compile-only >/dev/null

summary() {
  python3 - "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]}: {s['frames']} stereo frames, {s['fps']:.1f} frames/s, latency p50 {s['latency']['p50_ms']:.1f} ms, "
      f"p95 {s['latency']['p95_ms']:.1f} ms, max {s['latency']['max_ms']:.1f} ms")
for name, t in s['stages'].items():
    print(f"  stage {name:10s} mean {t['mean_ms']:6.2f} ms  p95 {t['p95_ms']:6.2f} ms")
for name, t in s['filters'].items():
    print(f"  filter {name:22s} mean {t['mean_ms']:6.2f} ms a run (one eye)")
PY
}

echo "== icv-run: 4 filters, 640x480 stereo, as fast as possible (2 threads)"
"$bin/icv-run" "${common[@]}" --detections /dev/null --stats "$out/icv-run-max.json" --quiet
summary "$out/icv-run-max.json" "as fast as possible"
echo "== icv-run: 4 filters, 640x480 stereo, paced at 30 frames/s (--realtime)"
"$bin/icv-run" "${common[@]}" --fps 30 --realtime --detections "$out/icv-run-30fps.jsonl" --stats "$out/icv-run-30fps.json" --quiet
summary "$out/icv-run-30fps.json" "paced at 30 fps"
