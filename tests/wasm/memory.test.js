// Repeated calls do not grow wasm memory: after a warm-up, 100 consecutive solves (and loads)
// leave the heap size where it was, and the bytes malloc holds within less than one smallest block
// per call of where they were: a leak of one block per call holds at least kRepeats × 16 B
// (dlmalloc's minimum chunk on wasm32), while the free lists' state may move the count by a chunk
// or two without any leak (geometry() shows +24 B after 100 calls and 0 after 1000).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { createInstance, examplesDir, readMesh, repoDir, testMeshes } from './helpers.js';

const kWarmup = 5;
const kRepeats = 100;
const kMinChunkBytes = 16;
const noLeak = (after, before, what) => assert.ok(after - before < kRepeats * kMinChunkBytes,
  `${what}: malloc holds ${after - before} B more after ${kRepeats} calls (a leak of one block per call holds ≥ ${kRepeats * kMinChunkBytes} B)`);

let mf;
before(async () => { mf = await createInstance(); });
after(() => mf?.dispose());

test(`${kRepeats} consecutive solves keep the heap size and the allocated bytes`, () => {
  // A design that runs every stage the pipeline has: cube.obj aligned to its features, customized metric.
  const mesh = path.join(examplesDir, 'cube.obj');
  const design = JSON.parse(fs.readFileSync(path.join(repoDir, 'examples', 'designs', 'cube-features.json'), 'utf8'));
  mf.loadMesh(readMesh(mesh), 'cube.obj');
  const solve = () => mf.solve(design, { metric: true });
  for (let i = 0; i < kWarmup; ++i) solve();
  const before = mf.memory();
  for (let i = 0; i < kRepeats; ++i) solve();
  const afterSolves = mf.memory();
  console.log(`# heap ${before.heapBytes} → ${afterSolves.heapBytes} B, allocated ${before.allocatedBytes} → ${afterSolves.allocatedBytes} B`);
  assert.equal(afterSolves.heapBytes, before.heapBytes, 'the wasm heap did not grow');
  noLeak(afterSolves.allocatedBytes, before.allocatedBytes, 'solves');
});

test(`${kRepeats} loads of the same mesh and failed loads keep the allocated bytes`, () => {
  const m = testMeshes()[0];
  const bytes = readMesh(m.path);
  const load = () => mf.loadMesh(bytes, m.file);
  const failLoad = () => assert.throws(() => mf.loadMesh(new Uint8Array([0x4f, 0x46, 0x46, 0x0a, 0x39]), 'x.off'), Error);
  for (let i = 0; i < kWarmup; ++i) { failLoad(); load(); mf.geometry(); }
  const before = mf.memory();
  for (let i = 0; i < kRepeats; ++i) { failLoad(); load(); mf.geometry(); }
  const afterLoads = mf.memory();
  assert.equal(afterLoads.heapBytes, before.heapBytes);
  noLeak(afterLoads.allocatedBytes, before.allocatedBytes, 'loads');
});
