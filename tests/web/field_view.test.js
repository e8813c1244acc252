// Field glyphs on the solver's refinement of the input (web/src/field_view.js, refinedGlyphSamples):
// each refined face carries its input face's vectors, and a sliver's one long glyph becomes many
// glyphs as small as the refined faces.
import test from 'node:test';
import assert from 'node:assert/strict';
import { buildFieldGlyphs, refinedGlyphSamples } from '../../web/src/field_view.js';
import { computeMeshInfo } from '../../web/src/mesh_info.js';

// Two input slivers side by side (100 long, 1 high) and their midpoint subdivision twice over: 16
// faces per input face, each similar to its parent at a quarter of its size.
function slivers() {
  const positions = [0, 0, 0, 100, 0, 0, 50, 1, 0, 100, 0, 0, 150, 1, 0, 50, 1, 0];
  const indices = [0, 1, 2, 3, 4, 5];
  return { positions: new Float32Array(positions), indices: new Uint32Array(indices) };
}
function subdivide(mesh, parentFace) {
  const p = Array.from(mesh.positions), out = [], parents = [];
  const vertex = (x) => { p.push(...x); return p.length / 3 - 1; };
  const at = (i) => p.slice(3 * i, 3 * i + 3);
  const mid = (a, b) => vertex(at(a).map((x, k) => (x + at(b)[k]) / 2));
  for (let f = 0; f < mesh.indices.length / 3; f++) {
    const [a, b, c] = mesh.indices.slice(3 * f, 3 * f + 3);
    const ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    out.push(a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca);
    for (let k = 0; k < 4; k++) parents.push(parentFace[f]);
  }
  return { positions: new Float32Array(p), indices: new Uint32Array(out), parentFace: new Int32Array(parents) };
}
// Segment lengths of a glyph object (pairs of points).
function armLengths(lines) {
  const a = lines.geometry.getAttribute('position').array, out = [];
  for (let o = 0; o < a.length; o += 6) out.push(Math.hypot(a[o + 3] - a[o], a[o + 4] - a[o + 1], a[o + 5] - a[o + 2]));
  return out;
}

test('refined faces carry their input face\'s vectors, and their glyphs are the refined faces\' size', () => {
  const input = slivers();
  const once = subdivide(input, [0, 1]);
  const refined = subdivide(once, once.parentFace);
  const N = 4;
  // Input face 0 along x, face 1 along the diagonal (a cross: u, v, −u, −v).
  const vectors = new Float32Array([1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0,
    Math.SQRT1_2, Math.SQRT1_2, 0, -Math.SQRT1_2, Math.SQRT1_2, 0, -Math.SQRT1_2, -Math.SQRT1_2, 0, Math.SQRT1_2, -Math.SQRT1_2, 0]);
  const samples = refinedGlyphSamples(refined, vectors, N, 2);
  assert.ok(samples, 'a fitting refinement is used');
  assert.equal(samples.info.faceCount, 32);
  for (let f = 0; f < 32; f++) {
    const p = refined.parentFace[f];
    assert.deepEqual(Array.from(samples.vectors.subarray(f * N * 3, (f + 1) * N * 3)), Array.from(vectors.subarray(p * N * 3, (p + 1) * N * 3)));
  }
  const before = armLengths(buildFieldGlyphs(computeMeshInfo(input.positions, input.indices), vectors, N));
  const after = armLengths(buildFieldGlyphs(samples.info, samples.vectors, N));
  assert.equal(after.length, 32 * N);
  // Two subdivisions quarter every face's size, and the arms with it (up to float rounding).
  assert.ok(Math.abs(Math.max(...after) - Math.max(...before) / 4) < 1e-4 * Math.max(...before), `${Math.max(...after)} vs ${Math.max(...before)}`);
});

test('a refinement that does not fit the input is not used', () => {
  const input = slivers();
  const refined = subdivide(input, [0, 1]);
  const vectors = new Float32Array(2 * 4 * 3).fill(1);
  assert.equal(refinedGlyphSamples(null, vectors, 4, 2), null);
  assert.equal(refinedGlyphSamples({ ...refined, parentFace: refined.parentFace.slice(1) }, vectors, 4, 2), null, 'a parent per face');
  assert.equal(refinedGlyphSamples({ ...refined, parentFace: refined.parentFace.map(() => 7) }, vectors, 4, 2), null, 'parents are input faces');
  assert.equal(refinedGlyphSamples(refined, vectors, 4, 3), null, 'vectors of the input\'s faces');
});
