#!/usr/bin/env node
// The quads bench side by side: joins bench_quads (native) and wasm_bench_quads.mjs (wasm, node) lines
// measured in the same run, one row per mesh and density: times, the wasm/native ratio, and the
// quality of the native run (the wasm run's is the same code; where the two differ it says so), with
// the peers' figures the issue quotes for this kind of machine printed below.
//   node bench/compare_quads.mjs quads_native.jsonl quads_wasm.jsonl
import fs from 'node:fs';

const read = (file) => (fs.existsSync(file) ? fs.readFileSync(file, 'utf8') : '').split('\n')
  .filter((l) => l.startsWith('{')).map((l) => JSON.parse(l));
const [nativeFile, wasmFile] = process.argv.slice(2);
if (!nativeFile || !wasmFile) {
  console.error('usage: node bench/compare_quads.mjs quads_native.jsonl quads_wasm.jsonl');
  process.exit(2);
}
const key = (r) => `${r.mesh} ${r.target_quads}`;
const wasm = new Map(read(wasmFile).filter((r) => r.mesh).map((r) => [key(r), r]));
const fmt = (v, d) => (v === null || v === undefined || Number.isNaN(v) ? '-' : Number(v).toFixed(d));
const yn = (b) => (b ? 'yes' : 'no');
const stages = (t) => (t ? `m ${fmt(t.metric, 2)} f ${fmt(t.field, 2)} p ${fmt(t.parameterization, 2)} q ${fmt(t.quads, 2)}` : '-');
const rows = [['mesh', '#T', 'target', 'native s', 'wasm s', 'wasm/native', 'native stages (metric field param quads)',
  'quads', 'pure', 'manifold', 'closed', 'repaired', 'problems', 'irregular', 'angle dev °', 'min SJ', 'size dev %', 'hausdorff', 'curve gaps (% length)']];
for (const n of read(nativeFile)) {
  const w = wasm.get(key(n));
  if (n.error) { rows.push([n.mesh ?? '-', '-', String(n.target_quads ?? '-'), `error: ${n.error}`]); continue; }
  const q = n.quads ?? {};
  const wq = w && !w.error ? w.quads ?? {} : null;
  const same = !wq || (wq.count === q.count && wq.pure_quad === q.pure_quad);
  rows.push([n.mesh, String(n.faces), String(n.target_quads || 'default'), fmt(n.median_s, 2),
    w ? (w.error ? `error: ${w.error}` : fmt(w.median_s, 2)) : '-', w && !w.error ? fmt(w.median_s / n.median_s, 2) : '-',
    stages(n.timings_s), String(q.count) + (same ? '' : ` (wasm ${wq.count})`), yn(q.pure_quad), yn(q.manifold), yn(q.closed),
    String(q.repaired_regions ?? 0), String((q.problems ?? []).length), String(q.irregular_vertices),
    fmt(q.angle_deviation_mean_deg, 2), fmt(q.min_scaled_jacobian, 3), fmt(q.size_deviation_pct, 1), fmt(q.hausdorff_rel, 4),
    q.curve_gaps === undefined ? '-' : `${q.curve_gaps} (${fmt(q.curve_gap_length_pct, 1)} %)`]);
}
const widths = rows[0].map((_, c) => Math.max(...rows.map((r) => (r[c] ?? '').length)));
for (const r of rows) console.log(r.map((v, c) => (v ?? '').padEnd(widths[c])).join('  '));
console.log(`wasm: the ${[...wasm.values()].find((r) => r.build)?.build ?? 'single'} module (MF_WASM_BUILD: threads, what a cross-origin-isolated page runs; single, what other pages run).`);
console.log('Peers on a 2-core machine (issue 6): fandisk → 4.4k quads: QuadriFlow 3.7 s, Instant Meshes 0.3 s, ' +
  'libigl MIQ + libQEx 2.0 s; igea → 18k quads: QuadriFlow 23–27 s, Instant Meshes 3.2 s, MIQ + libQEx 324 s. ' +
  'Target: full pipeline on igea ≤ 10 s native, ≤ 20 s wasm.');
