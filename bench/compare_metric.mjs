#!/usr/bin/env node
// Table-1-style rows of the metric stage: joins bench_metric --json (native) and wasm_bench_metric.mjs
// (wasm, node) lines measured in the same run, and prints each row with the wasm/native time ratio and
// the paper's closest Table 1 row beside it.
//   node bench/compare_metric.mjs metric_native.jsonl metric_wasm.jsonl
import fs from 'node:fs';

const read = (file) => fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.startsWith('{')).map((l) => JSON.parse(l));
const [nativeFile, wasmFile] = process.argv.slice(2);
if (!nativeFile || !wasmFile) {
  console.error('usage: node bench/compare_metric.mjs metric_native.jsonl metric_wasm.jsonl');
  process.exit(2);
}
const key = (r) => `${r.mesh} ${r.design}`;
const wasm = new Map(read(wasmFile).filter((r) => r.mesh && !r.error).map((r) => [key(r), r]));
const fmt = (v, d) => (v === null || v === undefined || Number.isNaN(v) ? '-' : Number(v).toFixed(d));
const rows = [['mesh', 'design', '#T', 'S/D/L/A/C', 'its', 'conv', 'native s', 'wasm s', 'wasm/native',
  'S_δ %', 'θ_δ °', 'peak MB', '| paper: model', '#T', 's', 'S_δ %', 'θ_δ °']];
for (const n of read(nativeFile)) {
  if (n.error || !n.constraints) { rows.push([n.mesh ?? '-', '-', '-', `error: ${n.error ?? n.status}`]); continue; }
  const w = wasm.get(key(n));
  const c = n.constraints;
  const p = n.paper ?? {};
  rows.push([n.mesh, n.design, String(n.faces), `${c.scales}/${c.doubles}/${c.lengths}/${c.angles}/${c.curves}`,
    String(n.iterations), n.converged ? 'yes' : 'no', fmt(n.time_s, 3), w ? fmt(w.time_s, 3) : '-',
    w ? fmt(w.time_s / n.time_s, 2) : '-', fmt(n.size_deviation_pct, 1), fmt(n.angle_deviation_deg, 2),
    fmt(n.peak_mb, 0), `| ${p.model ?? '-'}`, String(p.faces ?? '-'), fmt(p.time_s, 1),
    fmt(p.size_deviation_pct, 3), fmt(p.angle_deviation_deg, 3)]);
}
const widths = rows[0].map((_, c) => Math.max(...rows.map((r) => (r[c] ?? '').length)));
for (const r of rows) console.log(r.map((v, c) => (v ?? '').padEnd(widths[c])).join('  '));
console.log(`wasm: the ${[...wasm.values()].find((r) => r.build)?.build ?? 'single'} module (MF_WASM_BUILD: threads, what a cross-origin-isolated page runs; single, what other pages run).`);
console.log('S/D/L/A/C: uniform scales / double constraints / lengths / angles / curve faces per design.');
