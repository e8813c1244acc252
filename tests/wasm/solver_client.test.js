// SolverClient + the worker protocol, with the worker in a node worker_threads thread: promises per
// request, streamed progress, transfer, cancellation (terminate, re-create, reload) and crashes.
import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';

import { SolverClient } from '../../wasm/solver-client.js';
import { readMesh, testMeshes } from './helpers.js';
import { NodeWorker } from './node_worker.js';

const emptyDesign = { format: 'metricframe-design', version: 1 };
const workers = [];
const newClient = () => {
  const c = new SolverClient({ createWorker: () => { const w = new NodeWorker(); workers.push(w); return w; } });
  return c;
};

let client;
let mesh;
before(() => {
  client = newClient();
  mesh = testMeshes().find((m) => m.file === 'spot.obj') ?? testMeshes()[0];
});
after(() => client.dispose());

describe('SolverClient', () => {
  test('loadMesh resolves with the arrays and transfers the input bytes', async () => {
    const bytes = readMesh(mesh.path);
    const r = await client.loadMesh(bytes, mesh.file);
    assert.equal(bytes.byteLength, 0, 'the input buffer was transferred, not copied');
    assert.ok(r.positions instanceof Float32Array && r.indices instanceof Uint32Array);
    assert.equal(r.indices.length, 3 * r.report.mesh.faces);
  });

  test('a bad file rejects with the loader message; the client stays usable', async () => {
    await assert.rejects(client.loadMesh(new TextEncoder().encode('OFF\n3 1 0\n'), 'cut.off'), (e) => e instanceof Error && e.message.length > 0);
    await assert.rejects(client.loadMesh('nope', 'x.obj'), TypeError);
    const r = await client.loadMesh(readMesh(mesh.path), mesh.file);
    assert.ok(r.faces > 0);
  });

  test('requests answer in order with their own promises', async () => {
    const [g, m] = await Promise.all([client.geometry(), client.memory()]);
    assert.ok(g.thetaBar instanceof Float64Array);
    assert.ok(m.heapBytes > 0);
  });

  test('solve streams progress and resolves with the field', async () => {
    const seen = [];
    const r = await client.solve(emptyDesign, { metric: false }, { onProgress: (stage, fraction) => seen.push([stage, fraction]) });
    assert.ok(seen.length > 0, 'progress messages arrived');
    assert.ok(r.vectors instanceof Float32Array);
  });

  test('cancel() rejects the running request with "cancelled", restarts the worker and reloads the mesh', async () => {
    const restarts = client.restarts;
    const running = client.solve(emptyDesign, { metric: true });
    const queued = client.geometry();
    client.cancel();
    await assert.rejects(running, (e) => e instanceof Error && e.message === 'cancelled');
    await assert.rejects(queued, /cancelled/);
    assert.equal(client.restarts, restarts + 1);
    // no loadMesh: the new worker got the last mesh back
    const g = await client.geometry();
    assert.ok(g.area.length > 0);
  });

  test('cancel(id) of a queued request drops only that one, without a restart', async () => {
    const restarts = client.restarts;
    const running = client.geometry();
    const queued = client.solve(emptyDesign, { metric: false });
    client.cancel(queued.id);
    await assert.rejects(queued, /cancelled/);
    const g = await running;
    assert.ok(g.area.length > 0);
    assert.equal(client.restarts, restarts, 'the worker was kept');
    assert.ok((await client.memory()).heapBytes > 0, 'and answers later requests');
  });

  test('an AbortSignal cancels a solve', async () => {
    const controller = new AbortController();
    const p = client.solve(emptyDesign, { metric: true }, { signal: controller.signal });
    controller.abort();
    await assert.rejects(p, /cancelled/);
    assert.ok((await client.geometry()).area.length > 0);
  });

  test('a crashed worker is replaced; pending requests reject; the mesh is reloaded', async () => {
    const restarts = client.restarts;
    // The crash is scheduled before the worker starts the solve (it yields a task first).
    workers.at(-1).postMessage({ type: '__crash' });
    const pending = client.solve(emptyDesign, { metric: false });
    await assert.rejects(pending, (e) => e instanceof Error && /crashed: simulated crash/.test(e.message));
    assert.equal(client.restarts, restarts + 1);
    const g = await client.geometry();
    assert.ok(g.area.length > 0);
  });

  test('a worker that cannot start is retried a few times, then requests reject with the reason', async () => {
    let started = 0;
    const c = new SolverClient({ createWorker: () => { started++; return new NodeWorker({ failAtStart: true }); } });
    try {
      const messages = [];
      for (let i = 0; i < 5 && !messages.some((m) => /cannot start/.test(m)); ++i) {
        messages.push(await c.memory().then(() => 'resolved', (e) => e.message));
      }
      assert.ok(messages.every((m) => /failed to load/.test(m)), messages.join('; '));
      assert.match(messages.at(-1), /cannot start: .*failed to load/);
      assert.equal(started, 3, 'no endless restart loop');
      await assert.rejects(c.memory(), /cannot start/);
    } finally {
      c.dispose();
    }
  });

  test('dispose() rejects what is pending and later calls', async () => {
    const c = newClient();
    const p = c.memory();
    c.dispose();
    await assert.rejects(p, /disposed/);
    await assert.rejects(c.memory(), /disposed/);
  });
});
