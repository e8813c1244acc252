#!/usr/bin/env node
// wasm counterpart of bench/bench_metric.cpp: the metric stage (paper Sec. 3, Table 1) in the wasm
// module under node, one JSON line per mesh with the same keys as `bench_metric --json` where they
// exist (faces, iterations, converged, time_s = the metric stage's seconds, size_deviation_pct,
// angle_deviation_deg, energy_final), median of N runs of the whole solve call, metric stage timed by
// the module's own report (report.timings_s.metric). That is optimizeMetric's own time_s, the same
// figure bench_metric prints as time_s (the constraints are built outside it in both).
// --warmup W (default 1) untimed solves of the same mesh first: V8 compiles wasm in a baseline tier
// (Liftoff) and tiers up to TurboFan while running, so a first 0.1 s solve measured the compiler as
// much as the code (bunny, curvature: 0.368 s against 0.109 s native). time_first_s is the first
// solve's metric time, warm-up included, for comparison.
// Usage: node --no-experimental-fetch bench/wasm_bench_metric.mjs [--runs N] [--warmup W]
//          [--auto curvature,features,boundary,sizing] [--w-perp W] MESH...
//   --w-perp W: the design's curve orthogonality weight (parameters.w_perp; 0 by default, as bench_metric).
//   MF_WASM_DIST: folder of the built modules (default build/wasm-dist); MF_WASM_BUILD: threads (default) or single.
import fs from 'node:fs';
import path from 'node:path';

import { autosFrom, median, openWasmModule, wasmBuild } from './wasm_bench_module.mjs';


function parseArgs(argv) {
  const o = { runs: 1, warmup: 1, auto: 'curvature', wPerp: 0, meshes: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--runs') o.runs = Number(argv[++i]);
    else if (a === '--warmup') o.warmup = Number(argv[++i]);
    else if (a === '--auto') o.auto = String(argv[++i] ?? '');
    else if (a === '--w-perp') o.wPerp = Number(argv[++i]);
    else if (a.startsWith('-')) throw new Error(`unknown option ${a}`);
    else o.meshes.push(a);
  }
  if (!Number.isInteger(o.runs) || o.runs < 1) throw new Error('--runs must be a positive integer');
  if (!Number.isInteger(o.warmup) || o.warmup < 0) throw new Error('--warmup must be a non-negative integer');
  if (!(o.wPerp >= 0)) throw new Error('--w-perp must be a number >= 0');
  if (o.meshes.length === 0) throw new Error('no mesh given');
  return o;
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const mf = await openWasmModule();
  const auto = autosFrom(o.auto);
  const design = { format: 'metricframe-design', version: 1, auto, parameters: { w_perp: o.wPerp } };
  for (const file of o.meshes) {
    const name = path.basename(file);
    try {
      const mesh = mf.loadMesh(new Uint8Array(fs.readFileSync(file)), name);
      const times = [];
      let report, first;
      for (let i = 0; i < o.warmup; ++i) {
        const t = mf.solve(design, { metric: true }).report.timings_s.metric;
        if (first === undefined) first = t;
      }
      for (let i = 0; i < o.runs; ++i) {
        report = mf.solve(design, { metric: true }).report;
        times.push(report.timings_s.metric);
        if (first === undefined) first = report.timings_s.metric;
      }
      const m = report.metric ?? {};
      console.log(JSON.stringify({
        bench: 'metric_wasm', build: wasmBuild, mesh: name, faces: mesh.report?.mesh?.faces ?? mesh.faces, design: o.auto, runs: o.runs,
        warmup: o.warmup, time_s: +median(times).toFixed(6), time_first_s: +first.toFixed(6), iterations: m.iterations, converged: m.converged,
        energy_final: m.energy_final, size_deviation_pct: m.size_deviation_pct, angle_deviation_deg: m.angle_deviation_deg,
        memory: mf.memory(),
      }));
    } catch (e) {
      console.log(JSON.stringify({ bench: 'metric_wasm', mesh: name, error: e.message }));
    }
  }
  mf.dispose();
}

main().catch((e) => {
  console.error(`wasm_bench_metric: ${e.message}`);
  process.exit(2);
});
