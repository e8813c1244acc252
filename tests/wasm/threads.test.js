// The threaded module (metricframe_wasm_threads) against the single-threaded one: the core's thread
// splits (the Cholesky's subtrees and halved top supernodes, the metric's columns and products, the
// curvature's seeds) keep every sum in the order one thread gives, so the two builds must return the same
// bits, not merely close numbers. Checked on a full solve (metric with dense curvature constraints,
// field, seamless map, quads) of a shipped mesh large enough for the factorizations to split.
import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { createInstance, examplesDir, readMesh } from './helpers.js';

let single, threaded;
before(async () => {
  single = await createInstance('single');
  threaded = await createInstance('threads');
});
after(() => {
  single?.dispose();
  threaded?.dispose();
});

// The report without its clock readings (timings_s, metric.time_s).
const withoutTimings = (report) => JSON.parse(JSON.stringify(report, (key, value) => (key === 'timings_s' || key.endsWith('time_s') ? undefined : value)));

function sameBits(a, b, what) {
  assert.equal(a.length, b.length, `${what}: length`);
  const x = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
  const y = new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
  const first = x.findIndex((v, i) => v !== y[i]);
  assert.equal(first, -1, `${what}: first differing byte ${first}`);
}

test('the builds name themselves', () => {
  assert.equal(single.build, 'single');
  assert.equal(threaded.build, 'threads');
});

test('spot.obj, curvature design with quads: the threaded build returns the single build’s bits', () => {
  const design = { format: 'metricframe-design', version: 1, auto: { curvature: true, boundary: true }, parameters: { target_quads: 3000 } };
  const results = [single, threaded].map((mf) => {
    mf.loadMesh(readMesh(path.join(examplesDir, 'spot.obj')), 'spot.obj');
    return mf.solve(design, { metric: true, quads: true });
  });
  const [a, b] = results;
  assert.ok(a.report.quads.count > 1000, `a real quad mesh (${a.report.quads.count} quads)`);
  assert.deepEqual(withoutTimings(b.report), withoutTimings(a.report));
  for (const key of ['metricLog', 'vectors', 'uv', 'quadPositions', 'quadIndices', 'energyHistory']) sameBits(a[key], b[key], key);
});
