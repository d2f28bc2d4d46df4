#!/usr/bin/env bash
# Interpreted vs emitted vs emitted-after-pruning, median ms per frame on one thread.
#   tests/perf/run_emitted_perf.sh BUILD_DIR GENOME.json MANIFEST.json OUT_DIR
# Prunes the genome on the manifest's training pairs, emits both genomes, compiles them against a
# staged install of BUILD_DIR (pkg-config icvision) and times them on the manifest's frames.
set -euo pipefail
build=$1 genome=$2 manifest=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
prefix="$out/prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
"$prefix/bin/cgpip-prune" "$genome" --dataset "$manifest" --out "$out/pruned.json"
"$prefix/bin/cgpip-emit" "$genome" --name OriginalFilter --out "$out/src"
"$prefix/bin/cgpip-emit" "$out/pruned.json" --name PrunedFilter --out "$out/src"
c++ -std=c++20 -O2 -I"$out/src" "$here/emitted_perf_main.cpp" "$out/src/OriginalFilter.cpp" "$out/src/PrunedFilter.cpp" \
  -o "$out/emitted_perf" $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs --static icvision)
# Every frame of the manifest (training and test), at its own size.
mapfile -t frames < <(python3 - "$manifest" <<'PY'
import json, os, sys
m = json.load(open(sys.argv[1])); d = os.path.dirname(sys.argv[1])
for p in m["train"] + m.get("test", []): print(os.path.normpath(os.path.join(d, p["image"])))
PY
)
"$out/emitted_perf" "$genome" "$out/pruned.json" "${frames[@]}" --reps "${BENCH_REPS:-20}" | tee "$out/emitted.json"
