// The orbit stand-in of big meshes (web/src/viewer.js clusterDecimate): about the asked number of
// faces, a valid triangle mesh, and close to the surface it stands for.
import test from 'node:test';
import assert from 'node:assert/strict';
import { clusterDecimate } from '../../web/src/viewer.js';

// A UV sphere of radius r: rings × segments quads split in two, poles as fans.
function uvSphere(rings, segments, r = 1) {
  const pos = [0, 0, r];
  for (let i = 1; i < rings; i++) {
    const t = (Math.PI * i) / rings;
    for (let j = 0; j < segments; j++) {
      const p = (2 * Math.PI * j) / segments;
      pos.push(r * Math.sin(t) * Math.cos(p), r * Math.sin(t) * Math.sin(p), r * Math.cos(t));
    }
  }
  pos.push(0, 0, -r);
  const south = pos.length / 3 - 1, at = (i, j) => 1 + (i - 1) * segments + (j % segments);
  const idx = [];
  for (let j = 0; j < segments; j++) idx.push(0, at(1, j), at(1, j + 1));
  for (let i = 1; i < rings - 1; i++)
    for (let j = 0; j < segments; j++) idx.push(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1));
  for (let j = 0; j < segments; j++) idx.push(at(rings - 1, j), south, at(rings - 1, j + 1));
  return { positions: new Float32Array(pos), indices: new Uint32Array(idx), bbox: { min: [-r, -r, -r], max: [r, r, r] } };
}

const sphere = uvSphere(200, 400, 2);   // 159,600 faces: the size class that orbits as a stand-in

for (const target of [30000, 10000, 3000]) {
  test(`the stand-in of a ${sphere.indices.length / 3}-face sphere has about ${target} faces and lies on it`, () => {
    const g = clusterDecimate(sphere.positions, sphere.indices, sphere.bbox, target);
    const pos = g.attributes.position.array, idx = g.index.array;
    const V = pos.length / 3, F = idx.length / 3;
    // The cell size comes from a model (1.5 A/h² cells crossed, 2 triangles per vertex) that holds on
    // average, not per mesh: a factor of 2 either way is what it promises.
    assert.ok(F > target / 2 && F < 2 * target, `${F} faces for a target of ${target}`);
    for (let f = 0; f < F; f++) {
      const a = idx[3 * f], b = idx[3 * f + 1], c = idx[3 * f + 2];
      assert.ok(a < V && b < V && c < V, `face ${f} indexes a vertex that exists`);
      assert.ok(a !== b && b !== c && a !== c, `face ${f} has three distinct corners`);
    }
    // Each stand-in vertex is the mean of the sphere's vertices in one cell of size h = √(3A/target):
    // within h·√3 (the cell's diagonal) of the sphere, and inside it (a mean of points on a sphere).
    const h = Math.sqrt((3 * 4 * Math.PI * 4) / target);
    for (let v = 0; v < V; v++) {
      const d = Math.hypot(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
      assert.ok(d <= 2 + 1e-5 && d >= 2 - h * Math.sqrt(3), `vertex ${v} at radius ${d}`);
    }
  });
}

test('a coarser stand-in can be made from a finer one (the orbit steps coarser that way)', () => {
  const fine = clusterDecimate(sphere.positions, sphere.indices, sphere.bbox, 30000);
  const coarse = clusterDecimate(fine.attributes.position.array, fine.index.array, sphere.bbox, 3000);
  const F = coarse.index.count / 3;
  assert.ok(F > 1500 && F < 6000, `${F} faces`);
});
