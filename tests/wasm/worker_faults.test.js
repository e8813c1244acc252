// Browser/worker faults through SolverClient (wasm/solver-client.js) with the worker in a node
// worker_threads thread (node_worker.js): real out-of-memory in the wasm heap and in the worker's
// JS heap, a worker that hangs or exits silently, meshes too large for wasm memory refused up
// front, and cancel returning control in every state. After each fault the same client loads and
// solves again (the worker was replaced and the last mesh reloaded).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { after, describe, test } from 'node:test';

import { estimateMeshFaces, estimateMeshMemory, kWasmBytesPerFace, kWasmMemoryLimitBytes, SolverClient } from '../../wasm/solver-client.js';
import { formats, tet, tetrahedra, writeStlBinary } from '../cli/bad_input_catalogue.js';
import { examplesDir, readMesh } from './helpers.js';
import { NodeWorker } from './node_worker.js';

const emptyDesign = { format: 'metricframe-design', version: 1 };
const spotPath = `${examplesDir}/spot.obj`;
const tetBytes = () => formats[0].write(tet);  // OBJ
const clients = [];
const workerOf = new WeakMap();  // client → the NodeWorker it talks to now (through createWorker)
const newClient = (workerOptions = {}, clientOptions = {}) => {
  let last = null;
  const c = new SolverClient({ createWorker: () => (last = new NodeWorker(workerOptions)), ...clientOptions });
  workerOf.set(c, () => last);
  clients.push(c);
  return c;
};
const currentWorker = (client) => workerOf.get(client)();
after(() => clients.forEach((c) => c.dispose()));

// Resolves to the time (ms) the promise took to settle, and how.
async function settle(p) {
  const t0 = performance.now();
  try {
    return { value: await p, ms: performance.now() - t0 };
  } catch (error) {
    return { error, ms: performance.now() - t0 };
  }
}

async function expectUsable(client, faces) {
  const g = await client.geometry();
  assert.equal(g.area.length, faces, 'the last mesh was reloaded into the new worker');
  const r = await client.solve(emptyDesign, { metric: false });
  assert.ok(r.vectors.length > 0 && r.vectors.every(Number.isFinite));
}

describe('out of memory', () => {
  // The wasm heap starts at 32 MiB (wasm/CMakeLists.txt -sINITIAL_MEMORY) and a worker here may
  // not grow it: loading an 80k-triangle STL needs ~30 MiB more (igea: ~340 B per face beyond the
  // initial heap), so the C++ loader meets a failing allocation, exactly as in a browser at its
  // memory limit. The tetrahedron loaded before fits, and comes back in the new worker.
  test('a wasm heap that cannot grow: Error code out_of_memory, the worker replaced, the last mesh reloaded', async () => {
    const client = newClient({ wasmMemoryLimitBytes: 32 * 1024 ** 2 });
    assert.equal((await client.loadMesh(tetBytes(), 'tet.obj')).faces, 4);
    const restarts = client.restarts;
    const n = 200;  // n×n quads of a flat grid, two triangles each: 80,000 faces
    const V = [], F = [];
    for (let j = 0; j <= n; ++j) for (let i = 0; i <= n; ++i) V.push([i, j, 0]);
    for (let j = 0; j < n; ++j)
      for (let i = 0; i < n; ++i) {
        const a = j * (n + 1) + i;
        F.push([a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]);
      }
    const r = await settle(client.loadMesh(writeStlBinary({ V, F }), 'grid.stl'));
    assert.ok(r.error, 'the load failed');
    assert.equal(r.error.code, 'out_of_memory', r.error.message);
    assert.match(r.error.message, /ran out of memory .*limited to 2048 MiB.*restarted/);
    assert.equal(client.restarts, restarts + 1, 'a fresh worker (the old heap never shrinks)');
    await expectUsable(client, 4);
  });

  test('a worker whose JS heap runs out is replaced; the caller gets out_of_memory', async () => {
    const client = newClient({ resourceLimits: { maxOldGenerationSizeMb: 96 } });
    const mesh = await client.loadMesh(readMesh(spotPath), 'spot.obj');
    const pending = client.solve(emptyDesign, { metric: false });
    // node_worker.js: the worker thread fills its heap (the crash arrives before the solve starts)
    currentWorker(client).postMessage({ type: '__oom_js' });
    const r = await settle(pending);
    assert.ok(r.error);
    assert.equal(r.error.code, 'out_of_memory', r.error.message);
    await expectUsable(client, mesh.faces);
  });
});

describe('a worker that hangs or vanishes', () => {
  test('cancel() returns control at once from a hung worker; the next solve works', async () => {
    const client = newClient();
    const mesh = await client.loadMesh(tetBytes(), 'tet.obj');
    const stuck = client.solve(emptyDesign, { metric: false });
    currentWorker(client).postMessage({ type: '__hang' });  // spins before the solve starts
    const queued = client.memory();
    await new Promise((r) => setTimeout(r, 200));
    const t0 = performance.now();
    client.cancel();
    // cancel rejects synchronously: both promises are already settled when cancel() returns
    const [a, b] = await Promise.all([settle(stuck), settle(queued)]);
    assert.ok(performance.now() - t0 < 100, `control returned in ${performance.now() - t0} ms`);
    assert.equal(a.error?.code, 'cancelled');
    assert.equal(b.error?.code, 'cancelled');
    await expectUsable(client, mesh.faces);
  });

  test('solve {timeoutMs} cancels a solve that does not answer (code timeout)', async () => {
    const client = newClient();
    const mesh = await client.loadMesh(tetBytes(), 'tet.obj');
    currentWorker(client).postMessage({ type: '__hang' });
    const r = await settle(client.solve(emptyDesign, { metric: false }, { timeoutMs: 300 }));
    assert.equal(r.error?.code, 'timeout', r.error?.message);
    assert.match(r.error.message, /timed out after 0\.3 s/);
    await expectUsable(client, mesh.faces);
    await assert.rejects(client.solve(emptyDesign, {}, { timeoutMs: -1 }), TypeError);
  });

  test('a worker that exits without an error event is replaced; pending requests reject with the reason', async () => {
    const client = newClient();
    const mesh = await client.loadMesh(tetBytes(), 'tet.obj');
    const restarts = client.restarts;
    const pending = client.solve(emptyDesign, { metric: false });
    currentWorker(client).postMessage({ type: '__exit' });
    const r = await settle(pending);
    assert.match(r.error?.message ?? '', /stopped unexpectedly \(exit code 3\)/);
    assert.equal(client.restarts, restarts + 1);
    await expectUsable(client, mesh.faces);
  });

  test('cancel() while the worker is still starting, while a load runs, and twice in a row', async () => {
    const client = newClient();
    const first = client.loadMesh(readMesh(spotPath), 'spot.obj');  // the worker is still instantiating wasm
    client.cancel();
    assert.equal((await settle(first)).error?.code, 'cancelled');
    client.cancel();  // nothing pending: a no-op
    client.cancel();
    const m = await client.loadMesh(tetBytes(), 'tet.obj');
    assert.equal(m.faces, 4);
    // cancelling a second load leaves the first mesh in place (reloaded into the new worker)
    const second = client.loadMesh(readMesh(spotPath), 'spot.obj');
    client.cancel();
    assert.equal((await settle(second)).error?.code, 'cancelled');
    await expectUsable(client, 4);
  });
});

describe('meshes too large for the wasm heap are refused up front', () => {
  test('face estimates from each format, never more than the bytes can hold', () => {
    const mesh = tetrahedra(25);  // 100 faces
    for (const { fmt, ext, write } of formats) assert.equal(estimateMeshFaces(write(mesh), `m.${ext}`), 100, fmt);
    // a header claiming 2^31 faces counts only what its bytes can hold
    const lying = new TextEncoder().encode(`OFF\n4 ${2 ** 31} 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n`);
    assert.ok(estimateMeshFaces(lying, 'x.off') <= lying.length / 8);
    assert.equal(estimateMeshFaces(new Uint8Array(0), 'x.obj'), 0);
    assert.equal(estimateMeshMemory(new Uint8Array(0), 'x.stl').bytes, 0);
  });

  test('a 2.1M-triangle binary STL is refused with the limit and a suggestion; the bytes stay with the caller', async () => {
    const client = newClient();
    const faces = Math.ceil(kWasmMemoryLimitBytes / kWasmBytesPerFace) + 1000;
    const bytes = new Uint8Array(84 + 50 * faces);  // valid size; content never read
    new DataView(bytes.buffer).setUint32(80, faces, true);
    const t0 = performance.now();
    const r = await settle(client.loadMesh(bytes, 'huge.stl'));
    assert.ok(performance.now() - t0 < 2000, 'refused without sending it to the worker');
    assert.equal(r.error?.code, 'too_large', r.error?.message);
    assert.match(r.error.message, /^huge\.stl: mesh too large for the browser solver: about 2,098,152 faces .*2048 MiB limit; decimate it to under 2,097,152 faces .*native CLI/);
    assert.equal(bytes.byteLength, 84 + 50 * faces, 'not transferred: the caller still holds the bytes');
    assert.equal(client.restarts, 0, 'the worker was not involved');
    // and a small mesh loads fine on the same client
    assert.equal((await client.loadMesh(tetBytes(), 'tet.obj')).faces, 4);
  });

  test('memoryLimitBytes (embedders, tests) lowers the limit; spot is refused under 4 MiB, with that limit named', async () => {
    const client = newClient({}, { memoryLimitBytes: 4 * 1024 ** 2 });
    assert.equal(client.memoryLimitBytes, 4 * 1024 ** 2);
    const r = await settle(client.loadMesh(readMesh(spotPath), 'spot.obj'));
    assert.equal(r.error?.code, 'too_large');
    assert.match(r.error.message, /about 5,856 faces .* 4 MiB limit; decimate it to under 4,096 faces/);
    assert.throws(() => new SolverClient({ createWorker: () => new NodeWorker(), memoryLimitBytes: 0 }), TypeError);
  });

  test('the estimate is a lower bound for the heap a load + field solve really uses (spot)', async () => {
    // heapBytes never shrinks, so after load + solve it is the peak; the estimate must not exceed it
    // (or the client would refuse meshes that fit).
    const client = newClient();
    const bytes = readMesh(spotPath);
    const need = estimateMeshMemory(bytes, 'spot.obj');
    await client.loadMesh(bytes, 'spot.obj');
    await client.solve(emptyDesign, { metric: false });
    const { heapBytes } = await client.memory();
    assert.ok(need.bytes <= heapBytes, `estimate ${need.bytes} B ≤ peak heap ${heapBytes} B`);
    assert.equal(need.faces, 5856);
    assert.ok(fs.existsSync(spotPath));
  });
});
