// The JS API's geometry() over the wasm module: shapes and the invariants of core/geometry's
// conventions, seen through the boundary (the C++ tests check the same math natively).
import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';

import { createInstance, eulerCharacteristic, readMesh, testMeshes } from './helpers.js';

let mf;
before(async () => { mf = await createInstance(); });
after(() => mf?.dispose());

describe('geometry()', () => {
  for (const m of testMeshes()) {
    test(m.file, () => {
      const mesh = mf.loadMesh(readMesh(m.path), m.file);
      const g = mf.geometry();
      const nE = mesh.edges, nF = mesh.faces, nV = mesh.vertices;
      assert.ok(g.thetaBar instanceof Float64Array && g.area instanceof Float64Array);
      for (const [k, n] of [['thetaBar', nE], ['dihedral', nE], ['length', nE], ['feature', nE], ['boundary', nE],
                            ['edgeVertices', 2 * nE], ['edgeFaces', 2 * nE], ['area', nF], ['normals', 3 * nF],
                            ['centroids', 3 * nF], ['angleDefect', nV], ['corner', nV]]) {
        assert.equal(g[k].length, n, `${k} has ${n} entries`);
      }
      // Areas are positive (the loader removes degenerate faces) and sum to totalArea up to
      // summation rounding: n terms each off by ≤ ε relative → 1e-12 relative is generous.
      let sum = 0;
      for (const a of g.area) { assert.ok(a > 0); sum += a; }
      assert.ok(Math.abs(sum - g.totalArea) <= 1e-12 * g.totalArea * Math.max(1, Math.log2(nF)), 'Σ area = totalArea');
      // Gauss–Bonnet: Σ defect = 2πχ exactly in exact arithmetic; each defect is a sum of ≤ ~20
      // corner angles each within a few ulps of π, so the total error is ≲ 1e-15 · 20 · V.
      let defect = 0;
      for (const d of g.angleDefect) defect += d;
      const chi = eulerCharacteristic(mesh);
      assert.ok(Math.abs(defect - 2 * Math.PI * chi) <= 1e-13 * nV + 1e-9, `Σ defect ${defect} = 2π·${chi}`);
      // Boundary edges: one side has no face, thetaBar = 0 there (geometry.h).
      for (let e = 0; e < nE; ++e) {
        const open = g.edgeFaces[2 * e] < 0 || g.edgeFaces[2 * e + 1] < 0;
        assert.equal(g.boundary[e] === 1, open, `edge ${e}: boundary flag matches its faces`);
        if (open) assert.equal(g.thetaBar[e], 0);
        assert.ok(Number.isFinite(g.thetaBar[e]) && Math.abs(g.thetaBar[e]) <= Math.PI + 1e-12 || open);
      }
      for (const c of g.curves) assert.ok(c.vertices instanceof Uint32Array && c.vertices.length >= 2);
    });
  }

  test('options are validated by name', () => {
    const m = testMeshes()[0];
    mf.loadMesh(readMesh(m.path), m.file);
    assert.throws(() => mf.geometry({ feature_angel_deg: 30 }), /feature_angel_deg/);
    assert.throws(() => mf.geometry({ feature_angle_deg: 'x' }), /feature_angle_deg/);
    assert.throws(() => mf.geometry(42), TypeError);
    const strict = mf.geometry({ feature_angle_deg: 10 });
    const loose = mf.geometry({ feature_angle_deg: 170 });
    const count = (a) => a.reduce((s, x) => s + x, 0);
    assert.ok(count(strict.feature) >= count(loose.feature), 'a lower threshold marks at least as many feature edges');
  });
});
