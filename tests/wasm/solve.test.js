// The JS API's solve(): a field whose singularity indices obey Poincaré–Hopf, buffers of the
// documented shapes, progress, cancellation and refusals.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';

import { createInstance, eulerCharacteristic, examplesDir, readMesh, repoDir, testMeshes } from './helpers.js';

const emptyDesign = { format: 'metricframe-design', version: 1 };

let mf;
before(async () => { mf = await createInstance(); });
after(() => mf?.dispose());

describe('solve()', () => {
  for (const m of testMeshes({ maxFaces: 8000 })) {
    test(`${m.file}: Σ index = N·χ, vectors #F·N·3`, () => {
      const mesh = mf.loadMesh(readMesh(m.path), m.file);
      const stages = new Set();
      const r = mf.solve(emptyDesign, { metric: false, field_json: true }, (stage, fraction) => {
        assert.ok(fraction >= 0 && fraction <= 1, `fraction ${fraction} in [0, 1]`);
        stages.add(stage);
        return false;
      });
      const N = r.symmetry;
      const chi = eulerCharacteristic(mesh);
      assert.equal(N, 4, 'the default symmetry');
      // Poincaré–Hopf: indices (units of 1/N) sum to N·χ — an integer identity, no tolerance.
      assert.equal(r.indexSum, N * chi);
      let sum = 0;
      for (const i of r.singularityIndices) sum += i;
      assert.equal(sum, N * chi, 'Σ over the listed singularities');
      assert.equal(r.singularityVertices.length, r.singularityIndices.length);
      assert.equal(r.report.field.symmetry, N);
      assert.equal(r.report.field.index_sum, chi, 'the report counts the index sum in whole turns: χ');
      assert.equal(r.report.field.singularities, r.singularityVertices.length);
      assert.equal(r.vectors.length, mesh.faces * N * 3);
      assert.equal(r.faceCenters.length, mesh.faces * 3);
      assert.ok(r.vectors.every(Number.isFinite));
      assert.equal(typeof r.field, 'object');
      assert.equal(r.report.mesh.faces, mesh.faces);
      assert.ok(stages.has('field'), `progress reported the field stage (saw ${[...stages]})`);
    });
  }

  // The shipped example designs, each on the mesh its description names, with a customized metric.
  const designsDir = path.join(repoDir, 'examples', 'designs');
  for (const file of fs.readdirSync(designsDir).filter((f) => f.endsWith('.json'))) {
    test(`examples/designs/${file} with metric: Σ index = N·χ`, () => {
      const design = JSON.parse(fs.readFileSync(path.join(designsDir, file), 'utf8'));
      const meshFile = fs.readdirSync(examplesDir).find((f) => (design.description ?? '').startsWith(f))
        ?? `${file.split('-')[0]}.obj`;
      const mesh = mf.loadMesh(readMesh(path.join(examplesDir, meshFile)), meshFile);
      const r = mf.solve(design, { metric: true });
      assert.equal(r.indexSum, r.symmetry * eulerCharacteristic(mesh));
      assert.equal(r.vectors.length, mesh.faces * r.symmetry * 3);
    });
  }

  test('a progress callback returning true cancels with an Error', () => {
    const m = testMeshes()[0];
    mf.loadMesh(readMesh(m.path), m.file);
    assert.throws(() => mf.solve(emptyDesign, {}, () => true), (e) => e instanceof Error && e.code === 'cancelled' && e.message.length > 0);
    // the session is still usable
    assert.ok(mf.solve(emptyDesign, { metric: false }).vectors.length > 0);
  });

  test('an exception in the progress callback cancels and is rethrown', () => {
    const boom = new Error('boom');
    assert.throws(() => mf.solve(emptyDesign, {}, () => { throw boom; }), (e) => e === boom);
    assert.ok(mf.solve(emptyDesign, { metric: false }).vectors.length > 0);
  });

  test('bad designs and options are Errors naming the field', () => {
    assert.throws(() => mf.solve({ ...emptyDesign, bogus: 1 }), /bogus/);
    assert.throws(() => mf.solve({ ...emptyDesign, directions: [{ face: 1e9, direction: [1, 0, 0] }] }), /face/);
    assert.throws(() => mf.solve(emptyDesign, { metrik: true }), /metrik/);
    assert.throws(() => mf.solve(emptyDesign, { quads: 'yes' }), /quads/);
    assert.throws(() => mf.solve('{}'), TypeError);
    assert.throws(() => mf.solve(null), TypeError);
    assert.throws(() => mf.solve(emptyDesign, {}, 'not a function'), TypeError);
  });

  test('solve before any mesh is an Error', async () => {
    const fresh = await createInstance();
    try {
      assert.throws(() => fresh.solve(emptyDesign), /no mesh loaded/);
    } finally {
      fresh.dispose();
    }
    assert.throws(() => fresh.solve(emptyDesign), /disposed/);
  });

  // A map on a refinement of the input: a disk of radius 5 as a fan of 40 slivers from its centre
  // (each 9° wide and 10 grid cells long at 400 quads: the solver splits them for the parameterization,
  // as tests/core/pipeline/refine_for_parameterization_test.cpp measures on the same disk). The answer
  // then carries the refined mesh, and uv is per corner of its faces. (A square fan of 160 slivers
  // was used before: since extraction snaps the map to its integers its grid is exact unrefined.)
  test('a result on the refined mesh comes with uvMesh: positions, indices, parent faces', () => {
    const n = 40, R = 5, points = ['v 0 0 0'], faces = [];
    for (let i = 0; i < n; i++) points.push(`v ${R * Math.cos(2 * Math.PI * i / n)} ${R * Math.sin(2 * Math.PI * i / n)} 0`);
    for (let k = 0; k < n; k++) faces.push(`f 1 ${2 + k} ${2 + (k + 1) % n}`);
    const F = n;
    const polygonArea = 0.5 * n * R * R * Math.sin(2 * Math.PI / n);
    mf.loadMesh(new TextEncoder().encode(`${points.join('\n')}\n${faces.join('\n')}\n`), 'sliver-disk.obj');
    const r = mf.solve({ ...emptyDesign, auto: { boundary: true }, parameters: { target_quads: 400 } }, { quads: true });
    const q = r.report.quads;
    assert.ok(q.refined_faces > 0, 'the input was refined');
    assert.ok(r.uvMesh, 'uvMesh is there');
    const Fr = r.uvMesh.indices.length / 3;
    assert.equal(Fr, q.map_faces);
    assert.ok(Fr > F);
    assert.equal(r.uv.length, 6 * Fr, 'uv per corner of the refined faces');
    assert.equal(r.uvMesh.parentFace.length, Fr);
    const V = r.uvMesh.positions.length / 3;
    for (const v of r.uvMesh.indices) assert.ok(v < V);
    for (const f of r.uvMesh.parentFace) assert.ok(f < F, 'parents are input faces');
    // The curve coverage is measured on the refined mesh and named on the input: its one boundary
    // curve (the 40-gon turns by 9° at each vertex, no corner), its gap faces input faces.
    assert.equal(q.curves, 1);
    assert.ok(Number.isInteger(q.curve_gaps) && q.curve_gaps >= 0);
    for (const f of q.curve_gap_faces) assert.ok(f < F, `gap face ${f} is an input face`);
    // Every input face has a child, and the refined faces cover the input's area (bisection keeps it).
    assert.equal(new Set(r.uvMesh.parentFace).size, F);
    let area = 0;
    const P = r.uvMesh.positions, I = r.uvMesh.indices;
    for (let t = 0; t < Fr; t++) {
      const [a, b, c] = [I[3 * t], I[3 * t + 1], I[3 * t + 2]];
      area += 0.5 * Math.abs((P[3 * b] - P[3 * a]) * (P[3 * c + 1] - P[3 * a + 1]) - (P[3 * c] - P[3 * a]) * (P[3 * b + 1] - P[3 * a + 1]));
    }
    assert.ok(Math.abs(area - polygonArea) < 1e-3, `area ${area} against ${polygonArea}`);   // float32 positions of size ≤ 5: ~1e-6 relative per face
    // The map is there: 400 quads on an area of 78 make h ≈ 0.44, so the disk spans ~20 cells in u or v.
    let lo = Infinity, hi = -Infinity;
    for (let i = 0; i < r.uv.length; i += 2) { lo = Math.min(lo, r.uv[i]); hi = Math.max(hi, r.uv[i]); }
    assert.ok(hi - lo > 10, `uv span ${hi - lo}`);
    // quadPatch: per quad the repair whose patch it belongs to (-1: the field's grid), as many patch
    // quads as the report's repaired_quads.
    assert.ok(r.quadPatch instanceof Int32Array);
    assert.equal(r.quadPatch.length, r.quadIndices.length / 4);
    let inPatches = 0;
    for (const p of r.quadPatch) {
      assert.ok(p >= -1 && p < q.repairs.length, `patch id ${p}`);
      inPatches += p >= 0;
    }
    assert.equal(inPatches, q.repaired_quads);
  });
});

