#!/usr/bin/env node
// wasm counterpart of bench/bench_quads.cpp: the full pipeline with quadrangulation (metric + field +
// seamless map + extraction) in the wasm module under node, at each quad density, median of N runs of
// the whole solve call, with the quality of the last run — one JSON line per mesh and density in the
// shape bench_quads prints ("bench":"wasm" instead of "native"), so bench/compare_quads.mjs can put
// the two side by side.
// Usage: node --no-experimental-fetch bench/wasm_bench_quads.mjs [--runs N] [--targets 5000,20000]
//          [--auto curvature,features,boundary] MESH...
//   MF_WASM_DIST: folder of the built modules (default build/wasm-dist); MF_WASM_BUILD: threads (default) or single.
import fs from 'node:fs';
import path from 'node:path';
import { performance } from 'node:perf_hooks';

import { autosFrom, median, openWasmModule, wasmBuild } from './wasm_bench_module.mjs';


function parseArgs(argv) {
  const o = { runs: 1, targets: [5000, 20000], auto: 'curvature,features,boundary', meshes: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--runs') o.runs = Number(argv[++i]);
    else if (a === '--targets') o.targets = String(argv[++i] ?? '').split(',').map(Number);
    else if (a === '--auto') o.auto = String(argv[++i] ?? '');
    else if (a.startsWith('-')) throw new Error(`unknown option ${a}`);
    else o.meshes.push(a);
  }
  if (!Number.isInteger(o.runs) || o.runs < 1) throw new Error('--runs must be a positive integer');
  if (!o.targets.length || o.targets.some((t) => !Number.isInteger(t) || t < 0)) throw new Error('--targets: integers ≥ 0 (0: the default density)');
  if (o.meshes.length === 0) throw new Error('no mesh given');
  return o;
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const mf = await openWasmModule();
  const auto = autosFrom(o.auto);
  let failures = 0;
  for (const file of o.meshes) {
    const name = path.basename(file);
    let mesh;
    try {
      mesh = mf.loadMesh(new Uint8Array(fs.readFileSync(file)), name);
    } catch (e) {
      console.log(JSON.stringify({ bench: 'wasm', what: 'quads', mesh: name, error: e.message }));
      ++failures;
      continue;
    }
    for (const target of o.targets) {
      const design = { format: 'metricframe-design', version: 1, auto, ...(target > 0 ? { parameters: { target_quads: target } } : {}) };
      try {
        const seconds = [];
        let report;
        for (let i = 0; i < o.runs; ++i) {
          const t0 = performance.now();
          report = mf.solve(design, { metric: true, quads: true }).report;
          seconds.push((performance.now() - t0) / 1000);
        }
        const quads = { ...(report.quads ?? {}) };
        if (Array.isArray(quads.problems)) quads.problems = quads.problems.map(({ faces, ...rest }) => rest);
        if (Array.isArray(quads.repairs)) quads.repairs = quads.repairs.map(({ faces, ...rest }) => rest);
        const sorted = [...seconds].sort((a, b) => a - b);
        console.log(JSON.stringify({
          bench: 'wasm', build: wasmBuild, what: 'quads', mesh: name, faces: mesh.report?.mesh?.faces ?? mesh.faces, target_quads: target, runs: o.runs,
          median_s: +median(seconds).toFixed(6), min_s: +sorted[0].toFixed(6), max_s: +sorted[sorted.length - 1].toFixed(6),
          timings_s: report.timings_s, quads,
        }));
      } catch (e) {
        console.log(JSON.stringify({ bench: 'wasm', what: 'quads', mesh: name, target_quads: target, error: e.message }));
        ++failures;
      }
    }
  }
  mf.dispose();
  process.exit(failures ? 1 : 0);
}

main().catch((e) => {
  console.error(`wasm_bench_quads: ${e.message}`);
  process.exit(2);
});
