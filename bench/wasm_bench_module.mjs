// Shared by the wasm benchmarks under node (wasm_bench_metric.mjs, wasm_bench_quads.mjs): the module
// from MF_WASM_DIST (default build/wasm-dist), the median, and a design's automatic constraints from
// a --auto list such as "curvature,features,boundary,sizing".
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

import { createMetricframeWith } from '../wasm/metricframe-core.js';

const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const dist = process.env.MF_WASM_DIST ? path.resolve(process.env.MF_WASM_DIST) : path.join(repoDir, 'build', 'wasm-dist');

export async function openWasmModule() {
  const js = path.join(dist, 'metricframe_wasm.js');
  const wasm = path.join(dist, 'metricframe_wasm.wasm');
  if (!fs.existsSync(js) || !fs.existsSync(wasm)) throw new Error(`${dist} has no metricframe_wasm.js/.wasm: build the wasm module or set MF_WASM_DIST`);
  const factory = (await import(pathToFileURL(js).href)).default;
  return createMetricframeWith(factory, { wasmBinary: fs.readFileSync(wasm), moduleUrl: pathToFileURL(js).href });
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
