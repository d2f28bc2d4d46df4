#!/usr/bin/env bash
# `make bench`: every benchmark of docs/benchmarks.md, on the data in ../shared when it is there.
set -euo pipefail
build=${1:-build}
bin="$build/bin"
out=${BENCH_OUT:-out/bench}
mkdir -p "$out"
manifests=(datasets/vosvs-ycb-robot/*.json)
shared_present=0
[ -d ../shared/datasets/vosvs-ycb-robot ] && shared_present=1

echo "== function costs (320x240, one thread)"
"$bin/bench_functions" --benchmark_min_time=0.1 --benchmark_out="$out/functions.json" --benchmark_out_format=json

echo "== YARP client: 640x480 rgb at 30 frames/s over loopback (latency, allocations per frame)"
"$bin/bench_yarp" --frames 300 | tee "$out/yarp.txt"

echo "== icv-sim: rendering speed, and localisation on simulated streams (needs no ../shared)"
tests/perf/run_sim_bench.sh "$build" "$out/sim"

echo "== icv-autolearn: the scripted table scene, then 20 random icv-sim scenes (seeds 200-219; ~12 min on 2 cores)"
tests/perf/run_autolearn_bench.sh "$build" "$out"
tests/perf/run_autolearn_random.sh "$build" "$out/autolearn-random" 200 20 | tee "$out/autolearn-random.md"

echo "== saliency: Itti-Koch per frame (320x240 and 640x480, one core and both), spectral residual, a WTA step"
"$bin/bench_saliency" --benchmark_min_time=0.5 --benchmark_out="$out/saliency-speed.json" --benchmark_out_format=json

if [ "$shared_present" = 0 ]; then
  echo "bench: ../shared/datasets is absent; skipping the throughput, quality and baseline benchmarks" >&2
  exit 0
fi

echo "== throughput: 20,000 evaluations, gl_gelatin_box at 320x240, seed 1"
for threads in 1 2; do
  /usr/bin/time -f "peak RSS %M kB" "$bin/cgpip-evolve" --dataset datasets/vosvs-ycb-robot/gl_gelatin_box.json \
    --max-evals 20000 --seed 1 --threads "$threads" --quiet --out "$out/throughput-$threads.json" \
    --stats "$out/throughput-$threads.stats.json"
  python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(f\"threads $threads: {s['evaluations_per_second']:.0f} evaluations/s, {s['skipped_identical']} skipped identical, {s['reused_nodes']} reused node outputs\")" "$out/throughput-$threads.stats.json"
done

echo "== peak memory: two 640x480 training pairs (--max-side 0)"
/usr/bin/time -f "peak RSS %M kB" "$bin/cgpip-evolve" --dataset datasets/vosvs-ycb-robot/gl_gelatin_box.json \
  --max-side 0 --max-evals 3000 --threads 2 --quiet --out "$out/memory.json"

echo "== quality: 60 s on two threads per object, pooled test MCC"
"$bin/cgpip-quality" $(printf -- '--dataset %s ' "${manifests[@]}") --seconds "${BENCH_SECONDS:-60}" --threads 2 --json | tee "$out/quality.jsonl"

echo "== baselines on the same split"
"$bin/cgpip-baselines" --shared ../shared --max-side 320 | tee "$out/baselines.txt"

echo "== generated code: interpreted vs emitted vs emitted after pruning (640x480 frames, one thread)"
# The evolved standard-task filter of the throughput run above (gl_gelatin_box, seed 1), unless
# EMIT_GENOME names another genome.
tests/perf/run_emitted_perf.sh "$build" "${EMIT_GENOME:-$out/throughput-1.json}" \
  datasets/vosvs-ycb-robot/gl_gelatin_box.json "$out/emitted"

echo "== icv-run: four filters on a 640x480 stereo stream"
tests/perf/run_icv_run_perf.sh "$build" "$out/icv-run"

echo "== cgpip-bench: the ../shared suite, 20 s a task, seeds 1-3, two threads (baselines timed apart)"
/usr/bin/time -f "suite wall %e s" "$bin/cgpip-bench" suite datasets/suites/shared.json --quiet \
  --json "$out/suite.json" --markdown "$out/suite.md" --junit "$out/suite.xml" --html "$out/suite.html" || true
cat "$out/suite.md"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"suite: {len(r['tasks'])} tasks in {r['seconds']:.0f} s, of which baselines {r['baseline_seconds']:.0f} s\")" "$out/suite.json"

echo "== cgpip-bench: the same at 60 s a task, seed 1 (more search must not overfit more)"
"$bin/cgpip-bench" suite datasets/suites/shared.json --quiet --time-budget 60 --seeds 1 --no-baselines \
  --json "$out/suite-60s.json" --markdown "$out/suite-60s.md" || true
cat "$out/suite-60s.md"

echo "== cgpip-bench: the check splits kept aside (datasets/suites/check.json), 20 s, seeds 1-3"
"$bin/cgpip-bench" suite datasets/suites/check.json --quiet --json "$out/check.json" --markdown "$out/check.md" || true
cat "$out/check.md"
