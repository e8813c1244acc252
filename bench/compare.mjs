#!/usr/bin/env node
// Joins the JSON lines of bench_field (native) and wasm_bench.mjs (wasm) measured in the same run
// and prints medians side by side with the wasm/native ratio.
//   node bench/compare.mjs native.jsonl wasm.jsonl
import fs from 'node:fs';

const read = (file) => fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.startsWith('{')).map((l) => JSON.parse(l));
const [nativeFile, wasmFile] = process.argv.slice(2);
if (!nativeFile || !wasmFile) {
  console.error('usage: node bench/compare.mjs native.jsonl wasm.jsonl');
  process.exit(2);
}
const wasm = new Map(read(wasmFile).filter((r) => r.what && r.mesh).map((r) => [`${r.what} ${r.mesh}`, r]));
const rows = [['what', 'mesh', 'faces', 'native median (s)', 'wasm median (s)', 'wasm/native']];
for (const n of read(nativeFile)) {
  if (n.error) { rows.push([n.what ?? '-', n.mesh, '-', `error: ${n.error}`, '-', '-']); continue; }
  const w = wasm.get(`${n.what} ${n.mesh}`);
  rows.push([n.what, n.mesh, String(n.faces), n.median_s.toFixed(3), w ? w.median_s.toFixed(3) : '-',
             w ? (w.median_s / n.median_s).toFixed(2) : '-']);
}
const widths = rows[0].map((_, c) => Math.max(...rows.map((r) => r[c].length)));
for (const r of rows) console.log(r.map((v, c) => v.padEnd(widths[c])).join('  '));
