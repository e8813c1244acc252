// The per-face display data (web/src/mesh_info.js): a glyph's size follows the face's area, so a
// sliver's glyph stays about as small as the sliver is thin, not as long as it is long.
import test from 'node:test';
import assert from 'node:assert/strict';
import { computeMeshInfo } from '../../web/src/mesh_info.js';

test('the face size is the mean edge on an equilateral face and area-bound on a sliver', () => {
  const h = Math.sqrt(3) / 2;
  // Face 0: equilateral, edge 1. Face 1: a sliver 100 long and 0.01 high (area 0.5).
  const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0.5, h, 0, 0, 2, 0, 100, 2, 0, 50, 2.01, 0]);
  const indices = new Uint32Array([0, 1, 2, 3, 4, 5]);
  const info = computeMeshInfo(positions, indices);
  assert.ok(Math.abs(info.edgeLength[0] - 1) < 1e-6);
  assert.ok(Math.abs(info.faceSize[0] - 1) < 1e-6, `equilateral: ${info.faceSize[0]}`);
  // The sliver: mean edge (100 + 2·50.000001)/3 ≈ 66.7; the equilateral triangle of area 0.5 has edge
  // √(2/√3) ≈ 1.0746.
  assert.ok(info.edgeLength[1] > 66);
  assert.ok(Math.abs(info.faceSize[1] - Math.sqrt(2 / Math.sqrt(3))) < 1e-4, `sliver: ${info.faceSize[1]}`);
});
