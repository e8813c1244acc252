// The JS API's loadMesh over the wasm module: counts, buffers and refusals.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';

import { createInstance, eulerCharacteristic, hasShared, readMesh, sharedDir, sharedMeshTable, testMeshes } from './helpers.js';

let mf;
before(async () => { mf = await createInstance(); });
after(() => mf?.dispose());

describe('loadMesh: well-formed meshes', () => {
  for (const m of testMeshes({ maxFaces: 110000 })) {
    test(m.file, () => {
      const r = mf.loadMesh(readMesh(m.path), m.file);
      const rep = r.report.mesh;
      assert.ok(r.positions instanceof Float32Array && r.indices instanceof Uint32Array);
      assert.equal(r.positions.length, 3 * rep.vertices, 'positions hold #V·3 floats');
      assert.equal(r.indices.length, 3 * rep.faces, 'indices hold #F·3 ids');
      assert.equal(r.faces, rep.faces);
      assert.equal(r.vertices, rep.vertices);
      assert.equal(rep.euler_characteristic, eulerCharacteristic(r), 'report χ = V − E + F');
      let maxIndex = 0;
      for (const i of r.indices) maxIndex = Math.max(maxIndex, i);
      assert.ok(maxIndex < rep.vertices, 'every index names a vertex');
      assert.ok(r.positions.every(Number.isFinite), 'finite coordinates');
      if (m.triangles !== undefined) {  // shared suite: the README's independent counts
        assert.equal(rep.faces, m.triangles, 'faces as ../shared/meshes/README.md states');
        assert.equal(rep.vertices, m.vertices, 'vertices as README states');
        assert.equal(rep.boundary_loops, m.boundaryLoops, 'boundary loops as README states');
        assert.equal(rep.components, m.components, 'components as README states');
        assert.equal(rep.euler_characteristic, m.chi, 'χ as README states');
      }
    });
  }

  test('the returned buffers are copies that survive memory growth', () => {
    const small = testMeshes()[0];
    const first = mf.loadMesh(readMesh(small.path), small.file);
    const before = Float32Array.from(first.positions);
    // Loading a bigger mesh (or many) makes the heap grow; a view into wasm memory would detach.
    const big = hasShared ? path.join(sharedDir, 'skull.obj') : small.path;
    for (let i = 0; i < (hasShared ? 1 : 20); ++i) mf.loadMesh(readMesh(big), path.basename(big));
    assert.equal(first.positions.byteLength, before.byteLength, 'not detached');
    assert.deepEqual(first.positions, before);
  });
});

describe('loadMesh: bad input is an Error naming the problem', () => {
  const refuses = (bytes, name, pattern) => {
    assert.throws(() => mf.loadMesh(bytes, name), (e) => {
      assert.ok(e instanceof Error, 'an Error');
      assert.match(e.message, pattern);
      return true;
    });
  };

  test('empty file', () => refuses(new Uint8Array(0), 'empty.obj', /empty|no faces/i));
  test('garbage bytes', () => {
    const garbage = new Uint8Array(4096);
    let x = 12345;
    for (let i = 0; i < garbage.length; ++i) { x = (x * 1103515245 + 12345) >>> 0; garbage[i] = x >>> 24; }
    for (const name of ['garbage.obj', 'garbage.off', 'garbage.ply', 'garbage.stl', 'garbage']) {
      assert.throws(() => mf.loadMesh(garbage, name), (e) => e instanceof Error && e.message.length > 0 && e.code === 'invalid_input', name);
    }
  });
  test('truncated OFF', () => refuses(new TextEncoder().encode('OFF\n4 4 0\n0 0 0\n1 0 0\n'), 'cut.off', /truncat|missing|ends|expected/i));
  test('face with a bad index', () => refuses(new TextEncoder().encode('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n'), 'bad.obj', /index|vertex/i));
  test('NaN coordinate', () => refuses(new TextEncoder().encode('v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n'), 'nan.obj', /nan|finite|parse|number/i));

  if (hasShared) {
    test('messy/moebius.obj: non-orientable', () =>
      refuses(readMesh(path.join(sharedDir, 'messy', 'moebius.obj')), 'moebius.obj', /orient/i));
    test('the Error of a refused load carries the mesh report with the problem', () => {
      assert.throws(() => mf.loadMesh(readMesh(path.join(sharedDir, 'messy', 'beetle_nonmanifold.obj')), 'beetle.obj'), (e) => {
        assert.ok(Array.isArray(e.report?.problems) && e.report.problems.length > 0, 'report.problems');
        assert.ok(e.report.problems.some((p) => /manifold/.test(p.kind)), JSON.stringify(e.report.problems.map((p) => p.kind)));
        return true;
      });
    });
    test('messy/beetle_nonmanifold.obj: non-manifold', () =>
      refuses(readMesh(path.join(sharedDir, 'messy', 'beetle_nonmanifold.obj')), 'beetle_nonmanifold.obj', /manifold/i));
  }

  test('arguments of the wrong type are TypeErrors', () => {
    assert.throws(() => mf.loadMesh('v 0 0 0', 'x.obj'), TypeError);
    assert.throws(() => mf.loadMesh([1, 2, 3], 'x.obj'), TypeError);
    assert.throws(() => mf.loadMesh(new Uint8Array(3)), TypeError);
    assert.throws(() => mf.loadMesh(new Float32Array(3), 'x.obj'), TypeError);
  });

  test('a failed load leaves no mesh; a later good load works', () => {
    const good = testMeshes()[0];
    mf.loadMesh(readMesh(good.path), good.file);
    assert.throws(() => mf.loadMesh(new Uint8Array([1, 2, 3]), 'x.stl'), Error);
    assert.throws(() => mf.geometry(), /no mesh loaded/);
    const r = mf.loadMesh(readMesh(good.path), good.file);
    assert.ok(r.faces > 0);
  });

  test('the README lists the shared meshes this suite expects', () => {
    if (hasShared) assert.ok(sharedMeshTable().length >= 10, 'README table parsed');
    else assert.equal(fs.existsSync(path.join(sharedDir, 'README.md')), false);
  });
});
