// Native vs wasm: the same mesh gives the same θ̄ (hinge angles) and areas to 1e-12.
// The native side is `metricframe geometry MESH --json` of the native build (MF_NATIVE_BUILD,
// default build/native). Both builds run the same C++ with IEEE doubles; only libm (sin/cos/atan2
// of glibc vs musl) and compiler contraction may differ, by a few ulps of O(1) angles — 1e-12 is
// ~4500 ulps of π, a bound any real divergence (a different edge order, formula or branch) breaks.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';

import { createInstance, nativeBuildDir, readMesh, testMeshes } from './helpers.js';

const kTolerance = 1e-12;
const cli = path.join(nativeBuildDir, 'metricframe');

let mf;
before(async () => {
  if (!fs.existsSync(cli)) {
    throw new Error(`native CLI ${cli} is missing: build it (cmake --build build/native --target metricframe) or set MF_NATIVE_BUILD`);
  }
  mf = await createInstance();
});
after(() => mf?.dispose());

function native(meshPath) {
  const out = execFileSync(cli, ['geometry', meshPath, '--json'], { maxBuffer: 1 << 30, encoding: 'utf8' });
  return JSON.parse(out);
}

function maxDifference(a, b, { angles = false } = {}) {
  assert.equal(a.length, b.length, 'same element count');
  let worst = 0;
  for (let i = 0; i < a.length; ++i) {
    let d = a[i] - b[i];
    // Angles are equal modulo 2π: at ±π a few ulps may land on either side of the wrap.
    if (angles) d -= 2 * Math.PI * Math.round(d / (2 * Math.PI));
    worst = Math.max(worst, Math.abs(d));
  }
  return worst;
}

describe('θ̄ and areas: native = wasm', () => {
  for (const m of testMeshes({ maxFaces: 110000 })) {
    test(m.file, () => {
      const n = native(m.path);
      const mesh = mf.loadMesh(readMesh(m.path), m.file);
      const g = mf.geometry();
      assert.equal(n.mesh.faces, mesh.faces);
      assert.equal(n.mesh.edges, mesh.edges);
      const dTheta = maxDifference(g.thetaBar, n.thetaBar, { angles: true });
      const dArea = maxDifference(g.area, n.area);
      const areaScale = Math.max(...n.area);
      console.log(`# ${m.file}: max |Δθ̄| = ${dTheta.toExponential(2)}, max |Δarea|/max area = ${(dArea / areaScale).toExponential(2)}`);
      assert.ok(dTheta <= kTolerance, `max |θ̄_native − θ̄_wasm| = ${dTheta}`);
      assert.ok(dArea <= kTolerance * areaScale, `max |area_native − area_wasm| = ${dArea}`);
    });
  }
});
