#!/usr/bin/env node
// wasm benchmark: loadMesh, geometry and solve (Euclidean field; with --metric also the
// curvature-aligned customized metric) in the wasm module
// under node, median of N runs per mesh, one JSON line per measurement so a script can put them
// beside the native numbers (bench/bench_load etc.):
//   {"bench":"wasm","what":"load","mesh":"igea.obj","faces":268686,"runs":5,"median_s":…,"min_s":…,"max_s":…}
// Usage: node bench/wasm_bench.mjs [--runs N] [--no-solve] [--metric] MESH...
//   MF_WASM_DIST: folder of the built modules (default build/wasm-dist); MF_WASM_BUILD: threads (default) or single.
// Note: node's tiered compilation runs a single long wasm call partly in the baseline tier;
// `node --no-liftoff bench/wasm_bench.mjs` measures the optimized code only (TOOLCHAIN.md).
import fs from 'node:fs';
import path from 'node:path';
import { performance } from 'node:perf_hooks';
import { fileURLToPath } from 'node:url';

import { openWasmModule, wasmBuild } from './wasm_bench_module.mjs';

const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

function parseArgs(argv) {
  const o = { runs: 5, solve: true, metric: false, meshes: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--runs') o.runs = Number(argv[++i]);
    else if (a === '--no-solve') o.solve = false;
    else if (a === '--metric') o.metric = true;
    else if (a.startsWith('-')) throw new Error(`unknown option ${a}`);
    else o.meshes.push(a);
  }
  if (!Number.isInteger(o.runs) || o.runs < 1) throw new Error('--runs must be a positive integer');
  if (o.meshes.length === 0) {
    o.meshes = fs.readdirSync(path.join(repoDir, 'examples', 'meshes'))
      .filter((f) => /\.(obj|off|ply|stl)$/i.test(f)).map((f) => path.join(repoDir, 'examples', 'meshes', f));
  }
  return o;
}

function stats(seconds) {
  const s = [...seconds].sort((a, b) => a - b);
  const mid = s.length >> 1;
  const median = s.length % 2 ? s[mid] : (s[mid - 1] + s[mid]) / 2;
  return { runs: s.length, median_s: +median.toFixed(6), min_s: +s[0].toFixed(6), max_s: +s.at(-1).toFixed(6) };
}

function time(fn) {
  const t0 = performance.now();
  const r = fn();
  return [(performance.now() - t0) / 1000, r];
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const [initS, mf] = await (async () => {
    const t0 = performance.now();
    const m = await openWasmModule();
    return [(performance.now() - t0) / 1000, m];
  })();
  console.log(JSON.stringify({ bench: 'wasm', build: wasmBuild, what: 'instantiate', seconds: +initS.toFixed(6), node: process.version }));
  // Field only: no constraints, Euclidean metric. Metric: curvature-aligned (auto.curvature).
  const fieldDesign = { format: 'metricframe-design', version: 1 };
  const metricDesign = { format: 'metricframe-design', version: 1, auto: { curvature: true } };
  for (const file of o.meshes) {
    const name = path.basename(file);
    const bytes = new Uint8Array(fs.readFileSync(file));
    try {
      const loads = [];
      let mesh;
      for (let i = 0; i < o.runs; ++i) {
        const [s, r] = time(() => mf.loadMesh(bytes, name));
        loads.push(s);
        mesh = r;
      }
      console.log(JSON.stringify({ bench: 'wasm', what: 'load', mesh: name, faces: mesh.faces, bytes: bytes.length, ...stats(loads) }));
      const geo = [];
      for (let i = 0; i < o.runs; ++i) geo.push(time(() => mf.geometry())[0]);
      console.log(JSON.stringify({ bench: 'wasm', what: 'geometry', mesh: name, faces: mesh.faces, ...stats(geo) }));
      if (o.solve) {
        for (const metric of o.metric ? [false, true] : [false]) {
          const runs = [];
          const connectionField = [];  // timings_s.connection + timings_s.field of each run (bench_connection --json's counterpart)
          let report;
          for (let i = 0; i < o.runs; ++i) {
            const [s, r] = time(() => mf.solve(metric ? metricDesign : fieldDesign, { metric }));
            runs.push(s);
            report = r.report;
            connectionField.push((report.timings_s.connection ?? 0) + (report.timings_s.field ?? 0));
          }
          console.log(JSON.stringify({ bench: 'wasm', what: metric ? 'solve_metric' : 'solve_field', mesh: name, faces: mesh.faces,
                                        ...stats(runs), timings_s: report.timings_s }));
          if (metric) {
            console.log(JSON.stringify({ bench: 'wasm', what: 'connection_field', mesh: name, faces: mesh.faces, ...stats(connectionField) }));
          }
        }
      }
    } catch (e) {
      console.log(JSON.stringify({ bench: 'wasm', mesh: name, error: e.message }));
    }
  }
  console.log(JSON.stringify({ bench: 'wasm', what: 'memory', ...mf.memory() }));
  mf.dispose();
}

main().catch((e) => {
  console.error(`wasm_bench: ${e.message}`);
  process.exit(2);
});
