// Shared by the wasm benchmarks under node (wasm_bench_metric.mjs, wasm_bench_quads.mjs): the module
// from MF_WASM_DIST (default build/wasm-dist), the median, and a design's automatic constraints from
// a --auto list such as "curvature,features,boundary,sizing".
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { createMetricframeFromFolder } from '../wasm/metricframe-core.js';

const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const dist = process.env.MF_WASM_DIST ? path.resolve(process.env.MF_WASM_DIST) : path.join(repoDir, 'build', 'wasm-dist');

// MF_WASM_BUILD: "threads" (default: the threaded build, what a cross-origin-isolated page loads) or
// "single" (the single-threaded build, what every other page loads).
export const wasmBuild = process.env.MF_WASM_BUILD ?? 'threads';

export async function openWasmModule() {
  if (wasmBuild !== 'threads' && wasmBuild !== 'single') throw new Error(`MF_WASM_BUILD must be threads or single, not ${wasmBuild}`);
  return createMetricframeFromFolder(dist, wasmBuild);
}

export const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};

export function autosFrom(list) {
  const want = (k) => list.split(',').includes(k);
  const auto = {};
  if (want('curvature')) auto.curvature = true;
  if (want('features')) auto.features = true;
  if (want('boundary')) auto.boundary = true;
  if (want('sizing')) auto.feature_sizing = true;
  return auto;
}
