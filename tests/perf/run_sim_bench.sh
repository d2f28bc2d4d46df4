#!/usr/bin/env bash
# icv-sim figures (docs/benchmarks.md, "icv-sim"): rendering speed, and localisation on simulated
# streams with exact ground truth. Teacher recordings of datasets/sim/scenes/teacher.json (a 1.5 cm
# red ball moved to 100 positions at 0.4-0.6 m from the eyes, 10 random poses each, 0.5 px noise on
# the rows' blob centres, 2 grey levels of image noise) with a vergence encoder offset of 0, 1 and
# 2 degrees; for each: plain triangulation of the rows, icv-run's geometric localiser on the
# images (colour filter datasets/sim/scenes/RedBall.cpp), and icv-learn-loc's grouped 5-fold
# cross-validation of geometric (rigid and similarity fit), ann, hybrid and hybrid --refine. Then
# (issue 17) teacher recordings with the vergence held at 0 and 5 degrees, and at 5 degrees read as
# 0: every method's coverage and x / y / z error (docs/benchmarks.md, "Parallel eyes").
# Usage: run_sim_bench.sh BUILD OUT_DIR [FRAMES]
set -euo pipefail
build=$1
out=$2
frames=${3:-1000}
bin="$build/bin"
mkdir -p "$out"
scene=datasets/sim/scenes/teacher.json

echo "-- rendering speed: 300 frames, 4 objects, 320x240 and 640x480, 1 and 2 threads"
for size in 320x240 640x480; do
  for threads in 1 2; do
    rm -rf "$out/speed"
    /usr/bin/time -f "$size, $threads thread(s): %e s wall, %U s user, peak RSS %M kB" \
      "$bin/icv-sim" --scene "$scene" --frames 300 --seed 1 --image-size "$size" --threads "$threads" \
      --out "$out/speed" --quiet >/dev/null
  done
done
rm -rf "$out/speed"

inputs=img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head1_neck_roll_deg,head2_neck_yaw_deg
inputs=$inputs,head3_eyes_tilt_deg,head4_eyes_version_deg,head5_eyes_vergence_deg,torso0_yaw_deg,torso1_roll_deg
inputs=$inputs,torso2_pitch_deg
for v in 0 1 2; do
  rec="$out/rec_v$v"
  rows="$out/rows_v$v.csv"
  rm -rf "$rec" "$rows"
  echo "-- vergence encoder offset $v deg: $frames teacher frames"
  "$bin/icv-sim" --scene "$scene" --frames "$frames" --seed 1 --teacher "$rows" --teacher-noise 0.5 \
    --pixel-noise 2 --vergence-offset "$v" --out "$rec" --quiet | head -1
  echo -n "plain triangulation of the rows (0.5 px noise): "
  "$bin/sim-localisation-bench" rows --data "$rows" --calibration "$rec/icubEyes.ini" --head-version 2
  "$bin/icv-run" --filter ball=datasets/sim/scenes/RedBall.cpp --cache "$out/cache" \
    --left "datadumper:$rec/left" --right "datadumper:$rec/right" --localiser geometric --head-version 2 \
    --calibration "$rec/icubEyes.ini" --encoders "datadumper:$rec/head,datadumper:$rec/torso" \
    --detections "$out/detections_v$v.jsonl" --quiet
  echo -n "icv-run --localiser geometric on the images: "
  "$bin/sim-localisation-bench" detections --detections "$out/detections_v$v.jsonl" --truth "$rec/truth.jsonl" \
    --filter ball --object red_ball
  common=(--cv 5 --data "$rows" --inputs "$inputs" --targets target_x_mm,target_y_mm,target_z_mm --group target_id
    --calibration "$rec/icubEyes.ini" --image-size 320x240 --head-version 2 --hidden 16,16 --l2 1e-3)
  echo "icv-learn-loc compare (5 folds by target), 3D mean / median / p90 mm:"
  "$bin/icv-learn-loc" compare "${common[@]}" --methods geometric --no-scale | sed -n 's/^geometric  3d/  geometric, rigid fit     /p'
  "$bin/icv-learn-loc" compare "${common[@]}" --methods geometric,ann,hybrid |
    sed -n -e 's/^geometric  3d/  geometric, similarity fit/p' -e 's/^ann        3d/  ann                      /p' \
      -e 's/^hybrid     3d/  hybrid                   /p'
  "$bin/icv-learn-loc" compare "${common[@]}" --methods hybrid --refine | sed -n 's/^hybrid     3d/  hybrid --refine          /p'
done

# Issue 17: teacher sets whose vergence is held (0: parallel eyes; 5 degrees), and one whose eyes
# converge by 5 degrees while the encoder reads 0 (the Leitner data's case). Grouped 5-fold
# cross-validation of every method: coverage (rows with a position / rows) and the mean absolute
# error per axis, then where the hybrid's positions came from.
methods=geometric,ann,krr,hybrid,hybrid+krr
for set in "0 0" "5 0" "5 -5"; do
  read -r v off <<<"$set"
  rec="$out/rec_fixed_v${v}_o${off}"
  rows="$out/rows_fixed_v${v}_o${off}.csv"
  rm -rf "$rec" "$rows"
  echo "-- vergence held at $v deg, encoder offset $off deg: $frames teacher frames"
  "$bin/icv-sim" --scene "$scene" --frames "$frames" --seed 1 --teacher "$rows" --teacher-noise 0.5 \
    --pixel-noise 2 --vergence "$v" --vergence-offset "$off" --out "$rec" --quiet | head -1
  common=(--cv 5 --data "$rows" --inputs "$inputs" --targets target_x_mm,target_y_mm,target_z_mm --group target_id
    --calibration "$rec/icubEyes.ini" --image-size 320x240 --head-version 2 --hidden 16,16 --l2 1e-3 --json)
  "$bin/icv-learn-loc" compare "${common[@]}" --methods "$methods" >"$out/cv_fixed_v${v}_o${off}.json"
  "$bin/icv-learn-loc" compare "${common[@]}" --methods geometric,hybrid,hybrid+krr --refine \
    >"$out/cv_fixed_v${v}_o${off}_refine.json"
  python3 - "$out/cv_fixed_v${v}_o${off}.json" "$out/cv_fixed_v${v}_o${off}_refine.json" <<'PY'
import json, sys
print("  method               coverage  x / y / z / 3D mean abs. error, mm   sources")
for path, suffix in ((sys.argv[1], ""), (sys.argv[2], " --refine")):
    for name, m in json.load(open(path))["methods"].items():
        e = m["abs_error"]
        axes = " / ".join(f"{e[a]['mean']:.1f}" for a in ("target_x_mm", "target_y_mm", "target_z_mm", "3d"))
        sources = ", ".join(f"{k} {v}" for k, v in sorted(m["sources"].items()))
        print(f"  {name + suffix:20s} {100 * m['coverage']:6.1f}%   {axes:36s} {sources}")
PY
done
