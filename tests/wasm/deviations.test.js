// The per-face error arrays of solve() (faceSizeDeviationPct, faceAngleDeviationDeg; the web app's
// error heatmaps): #F entries, NaN exactly on the faces without a size (angle) constraint, finite and
// ≥ 0 on the others, and consistent with the report's Table 1 means S_δ and θ_δ. A face's value is the
// largest deviation among the constraints on it, S_δ / θ_δ the mean over the same constraints, so
// max over faces ≥ mean ≥ min over faces (up to float32 rounding of the arrays: relative 1e-6).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';

import { createInstance, examplesDir, readMesh, repoDir } from './helpers.js';

let mf;
before(async () => { mf = await createInstance(); });
after(() => mf?.dispose());

const kRel = 1e-6;   // float32 storage of a double: relative error ≤ 2⁻²⁴ ≈ 6e-8

function finiteStats(values) {
  let n = 0, min = Infinity, max = -Infinity;
  for (const v of values) if (!Number.isNaN(v)) { assert.ok(Number.isFinite(v) && v >= 0, `a deviation is finite and ≥ 0 (got ${v})`); n++; min = Math.min(min, v); max = Math.max(max, v); }
  return { n, min, max };
}

describe('per-face metric deviations', () => {
  test('scale regions (bob-scales): size error on exactly the painted faces, no angle error', () => {
    const design = JSON.parse(fs.readFileSync(path.join(repoDir, 'examples/designs/bob-scales.json'), 'utf8'));
    const mesh = mf.loadMesh(readMesh(path.join(examplesDir, 'bob_small.obj')), 'bob_small.obj');
    const r = mf.solve(design, { metric: true });
    assert.ok(r.faceSizeDeviationPct instanceof Float32Array);
    assert.equal(r.faceSizeDeviationPct.length, mesh.faces);
    assert.equal(r.faceAngleDeviationDeg.length, mesh.faces);
    const painted = new Set(design.scales.flatMap((s) => s.faces));
    for (let f = 0; f < mesh.faces; f++) {
      assert.equal(Number.isNaN(r.faceSizeDeviationPct[f]), !painted.has(f), `face ${f}: NaN iff unpainted`);
      assert.ok(Number.isNaN(r.faceAngleDeviationDeg[f]), `face ${f}: no angle constraint`);
    }
    const s = finiteStats(r.faceSizeDeviationPct);
    const mean = r.report.metric.size_deviation_pct;
    assert.ok(s.max >= mean * (1 - kRel), `max ${s.max} ≥ S_δ ${mean}`);
    assert.ok(s.min <= mean * (1 + kRel) + 1e-12, `min ${s.min} ≤ S_δ ${mean}`);
  });

  test('a frame (double constraint): size and angle errors on its face only', () => {
    const mesh = mf.loadMesh(readMesh(path.join(examplesDir, 'spot.obj')), 'spot.obj');
    const face = 100;
    // Two unit vectors in face 100's plane at 60°, from its corners (indices of loadMesh).
    const P = (k) => Array.from(mesh.positions.subarray(3 * mesh.indices[3 * face + k], 3 * mesh.indices[3 * face + k] + 3));
    const [a, b, c] = [P(0), P(1), P(2)];
    const sub = (x, y) => x.map((v, i) => v - y[i]);
    const unit = (x) => { const l = Math.hypot(...x); return x.map((v) => v / l); };
    const u = unit(sub(b, a));
    const w0 = sub(c, a);
    const dot = w0.reduce((t, v, i) => t + v * u[i], 0);
    const v = unit(w0.map((x, i) => x - dot * u[i]));           // in-plane, ⟂ u
    const d2 = u.map((x, i) => 0.5 * x + Math.sqrt(3) / 2 * v[i]);
    const design = { format: 'metricframe-design', version: 1, frames: [{ face, d1: u, d2, l1: 0.02, l2: 0.05 }] };
    const r = mf.solve(design, { metric: true });
    for (let f = 0; f < mesh.faces; f++) {
      assert.equal(Number.isNaN(r.faceAngleDeviationDeg[f]), f !== face, `face ${f}: angle error iff the frame's face`);
      assert.equal(Number.isNaN(r.faceSizeDeviationPct[f]), f !== face, `face ${f}: size error iff the frame's face`);
    }
    // One angle constraint: its face's value is θ_δ itself; one double constraint: S_δ averages its two
    // lengths, the face shows the larger, so S_δ ≤ value ≤ 2·S_δ.
    assert.ok(Math.abs(r.faceAngleDeviationDeg[face] - r.report.metric.angle_deviation_deg) <= kRel * Math.max(1e-9, r.report.metric.angle_deviation_deg) + 1e-7);
    const S = r.report.metric.size_deviation_pct;
    assert.ok(r.faceSizeDeviationPct[face] >= S * (1 - kRel) && r.faceSizeDeviationPct[face] <= 2 * S * (1 + kRel) + 1e-9);
  });

  test('no metric stage: empty arrays', () => {
    mf.loadMesh(readMesh(path.join(examplesDir, 'cube.obj')), 'cube.obj');
    const r = mf.solve({ format: 'metricframe-design', version: 1 }, { metric: false });
    assert.equal(r.faceSizeDeviationPct.length, 0);
    assert.equal(r.faceAngleDeviationDeg.length, 0);
  });
});
