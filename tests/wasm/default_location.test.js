// wasm/metricframe.js finds the module at its default place, ../build/wasm-dist next to wasm/, with
// no options (the way the web app and worker use it). Checked on a copy of the layout in a temporary
// folder holding the module under test, so it runs whichever build MF_WASM_DIST names.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { examplesDir, modulePaths, readMesh, repoDir } from './helpers.js';

const root = fs.mkdtempSync(path.join(os.tmpdir(), 'metricframe-layout-'));
after(() => fs.rmSync(root, { recursive: true, force: true }));

test('createMetricframe() with no options loads build/wasm-dist/metricframe_wasm.{js,wasm}', async () => {
  const { js, wasm } = modulePaths();
  fs.mkdirSync(path.join(root, 'wasm'));
  fs.mkdirSync(path.join(root, 'build', 'wasm-dist'), { recursive: true });
  for (const f of ['metricframe.js', 'metricframe-core.js']) fs.copyFileSync(path.join(repoDir, 'wasm', f), path.join(root, 'wasm', f));
  fs.copyFileSync(js, path.join(root, 'build', 'wasm-dist', 'metricframe_wasm.js'));
  fs.copyFileSync(wasm, path.join(root, 'build', 'wasm-dist', 'metricframe_wasm.wasm'));
  const { createMetricframe } = await import(pathToFileURL(path.join(root, 'wasm', 'metricframe.js')).href);
  const mf = await createMetricframe();
  try {
    const r = mf.loadMesh(readMesh(path.join(examplesDir, 'cube.obj')), 'cube.obj');
    assert.equal(r.indices.length, 3 * r.faces);
    assert.ok(r.faces > 0);
  } finally {
    mf.dispose();
  }
  await assert.rejects(createMetricframe(null), TypeError);
});

test('a missing .wasm is an Error naming the file', async () => {
  const { createMetricframe } = await import(pathToFileURL(path.join(root, 'wasm', 'metricframe.js')).href);
  await assert.rejects(createMetricframe({ wasmUrl: pathToFileURL(path.join(root, 'nope.wasm')).href }), /nope\.wasm/);
});
