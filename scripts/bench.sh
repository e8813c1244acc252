#!/usr/bin/env bash
# npm run bench: native and wasm benchmarks side by side, in one run, medians and wasm/native ratios.
# Uses ../shared/meshes (the bench meshes); without it, the shipped examples.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >/dev/null
bash scripts/build.sh >/dev/null
M=../shared/meshes
if [ -d "$M" ]; then
  LOAD_MESHES=("$M/bunny.off" "$M/dragon.off" "$M/skull.obj" "$M/igea.obj")
  FIELD_MESHES=("$M/bunny.off" "$M/dragon.off" "$M/skull.obj" "$M/igea.obj")
  METRIC_MESHES=("$M/fandisk.off" "$M/camelhead.off" "$M/bunny.off" "$M/dragon.off" "$M/skull.obj" "$M/igea.obj")
  QUAD_MESHES=("$M/fandisk.off" "$M/camelhead.off" "$M/bunny.off")
  # The scans with their Table-1 design (dense curvature, no feature curves: with features igea's metric
  # is nonlinear on 108 strip terms and takes minutes; see the issue notes).
  SCAN_QUAD_MESHES=("$M/skull.obj" "$M/igea.obj")
else
  echo "(../shared/meshes absent: benchmarking the shipped examples only)"
  LOAD_MESHES=(examples/meshes/spot.obj examples/meshes/bob_small.obj)
  FIELD_MESHES=("${LOAD_MESHES[@]}"); METRIC_MESHES=("${LOAD_MESHES[@]}"); QUAD_MESHES=(examples/meshes/bob_small.obj)
  SCAN_QUAD_MESHES=()
fi
B=build/native
run() { if [ -x "$1" ]; then "$@"; else echo "($1 not built)"; fi; }
echo "== mesh loading (native)";           run $B/bench_load "${LOAD_MESHES[@]}"
echo "== metric optimization, Table-1 rows: native and wasm (node) side by side, medians of 3 after a warm-up, interleaved per mesh"
mkdir -p build/bench
if [ -d "$M" ]; then  # the three designs of Table 1's kinds
  METRIC_ROWS=("features,sizing $M/fandisk.off" "boundary $M/camelhead.off" "curvature $M/bunny.off" "curvature $M/dragon.off"
               "curvature $M/skull.obj" "curvature $M/igea.obj")
else
  METRIC_ROWS=(); for m in "${METRIC_MESHES[@]}"; do METRIC_ROWS+=("curvature $m"); done
fi
: > build/bench/metric_native.jsonl; : > build/bench/metric_wasm.jsonl; : > build/bench/metric_wasm_single.jsonl
# wasm: the threaded module (a cross-origin-isolated page) and the single-threaded one (any other page)
for row in "${METRIC_ROWS[@]}"; do
  read -r autos mesh <<< "$row"
  $B/bench_metric --json --runs 3 --warmup 1 --auto "$autos" "$mesh" >> build/bench/metric_native.jsonl || true
  node --no-experimental-fetch bench/wasm_bench_metric.mjs --runs 3 --warmup 1 --auto "$autos" "$mesh" >> build/bench/metric_wasm.jsonl || true
  MF_WASM_BUILD=single node --no-experimental-fetch bench/wasm_bench_metric.mjs --runs 3 --warmup 1 --auto "$autos" "$mesh" >> build/bench/metric_wasm_single.jsonl || true
done
node bench/compare_metric.mjs build/bench/metric_native.jsonl build/bench/metric_wasm.jsonl
echo "-- the same rows against the single-threaded wasm module"
node bench/compare_metric.mjs build/bench/metric_native.jsonl build/bench/metric_wasm_single.jsonl
if [ -d "$M" ]; then
  echo "== curvature tensor: every face's own ball vs the seeded interpolation (native, side by side)"
  run $B/bench_curvature --runs 3 "$M/skull.obj" "$M/igea.obj"
fi
echo "== g-connection (native)";           run $B/bench_connection "${FIELD_MESHES[@]}"
echo "== quadrangulation, full pipeline: native and wasm (node) side by side"
run $B/bench_quads --targets 5000,20000 "${QUAD_MESHES[@]}" > build/bench/quads_native.jsonl || true
node --no-experimental-fetch bench/wasm_bench_quads.mjs --targets 5000,20000 "${QUAD_MESHES[@]}" > build/bench/quads_wasm.jsonl || true
if [ ${#SCAN_QUAD_MESHES[@]} -gt 0 ]; then
  run $B/bench_quads --targets 5000,20000 --auto curvature,boundary "${SCAN_QUAD_MESHES[@]}" >> build/bench/quads_native.jsonl || true
  node --no-experimental-fetch bench/wasm_bench_quads.mjs --targets 5000,20000 --auto curvature,boundary "${SCAN_QUAD_MESHES[@]}" >> build/bench/quads_wasm.jsonl || true
fi
node bench/compare_quads.mjs build/bench/quads_native.jsonl build/bench/quads_wasm.jsonl
if [ ${#SCAN_QUAD_MESHES[@]} -gt 0 ]; then
  echo "-- the scans against the single-threaded wasm module"
  MF_WASM_BUILD=single node --no-experimental-fetch bench/wasm_bench_quads.mjs --targets 5000,20000 --auto curvature,boundary "${SCAN_QUAD_MESHES[@]}" > build/bench/quads_wasm_single.jsonl || true
  node bench/compare_quads.mjs build/bench/quads_native.jsonl build/bench/quads_wasm_single.jsonl
fi
echo "== field factorisation: Eigen SimplicialLDLT vs our SupernodalCholesky (native, side by side)"
run $B/bench_cholesky --runs 3 "${FIELD_MESHES[@]}"
echo "== field solve, metric + field, and g-connection + field: native and wasm (node), side by side, medians of 5 (the first run of a process pays its page faults)"
mkdir -p build/bench
$B/bench_field --runs 5 "${FIELD_MESHES[@]}" > build/bench/native.jsonl || true
$B/bench_field --runs 3 --metric "${FIELD_MESHES[@]}" >> build/bench/native.jsonl || true
$B/bench_connection --json --metric curvature --runs 3 "${FIELD_MESHES[@]}" >> build/bench/native.jsonl || true
node --no-experimental-fetch bench/wasm_bench.mjs --runs 5 --metric "${FIELD_MESHES[@]}" > build/bench/wasm.jsonl || true
node bench/compare.mjs build/bench/native.jsonl build/bench/wasm.jsonl
