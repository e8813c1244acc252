// wasm/metricframe.js finds the module at its default place, ../build/wasm-dist next to wasm/, with
// no options (the way the web app and worker use it). Checked on a copy of the layout in a temporary
// folder holding both modules (single and threaded) of MF_WASM_DIST.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { examplesDir, modulePaths, readMesh, repoDir } from './helpers.js';

const root = fs.mkdtempSync(path.join(os.tmpdir(), 'metricframe-layout-'));
after(() => fs.rmSync(root, { recursive: true, force: true }));

test('createMetricframe() loads build/wasm-dist with no options: the threaded build where shared memory is, else the single one', async () => {
  const dist = path.join(root, 'build', 'wasm-dist');
  fs.mkdirSync(path.join(root, 'wasm'));
  fs.mkdirSync(dist, { recursive: true });
  for (const f of ['metricframe.js', 'metricframe-core.js']) fs.copyFileSync(path.join(repoDir, 'wasm', f), path.join(root, 'wasm', f));
  for (const build of ['single', 'threads']) {
    for (const f of Object.values(modulePaths(build))) fs.copyFileSync(f, path.join(dist, path.basename(f)));
  }
  const { createMetricframe, canRunThreads } = await import(pathToFileURL(path.join(root, 'wasm', 'metricframe.js')).href);
  assert.equal(canRunThreads(), true);   // node has SharedArrayBuffer and no page to isolate
  for (const [options, build] of [[undefined, 'threads'], [{ threads: true }, 'threads'], [{ threads: false }, 'single']]) {
    const mf = await createMetricframe(options);
    try {
      assert.equal(mf.build, build);
      const r = mf.loadMesh(readMesh(path.join(examplesDir, 'cube.obj')), 'cube.obj');
      assert.equal(r.indices.length, 3 * r.faces);
      assert.ok(r.faces > 0);
    } finally {
      mf.dispose();
    }
  }
  await assert.rejects(createMetricframe(null), TypeError);
  await assert.rejects(createMetricframe({ threads: 2 }), /threads must be true, false or 'auto'/);
  await assert.rejects(createMetricframe({ threads: true, wasmUrl: 'x.wasm' }), /single-threaded build/);
});

test('without shared memory (a page that is not cross-origin isolated) the threaded build is refused by name and auto picks the single one', async () => {
  const { createMetricframe, canRunThreads } = await import(pathToFileURL(path.join(root, 'wasm', 'metricframe.js')).href);
  const saved = globalThis.SharedArrayBuffer;
  try {
    globalThis.SharedArrayBuffer = undefined;
    assert.equal(canRunThreads(), false);
    await assert.rejects(createMetricframe({ threads: true }), /needs SharedArrayBuffer.*cross-origin isolated/);
    const mf = await createMetricframe();
    try {
      assert.equal(mf.build, 'single');
    } finally {
      mf.dispose();
    }
  } finally {
    globalThis.SharedArrayBuffer = saved;
  }
});

test('a threaded module that fails to start: auto falls back to the single one, threads: true says why', async () => {
  const dist = path.join(root, 'build', 'wasm-dist');
  const wasm = path.join(dist, 'metricframe_wasm_threads.wasm');
  const good = fs.readFileSync(wasm);
  const { createMetricframe } = await import(pathToFileURL(path.join(root, 'wasm', 'metricframe.js')).href);
  const warn = console.warn;
  const warnings = [];
  try {
    fs.writeFileSync(wasm, good.subarray(0, 1000));   // truncated: it does not compile
    console.warn = (text) => warnings.push(String(text));
    await assert.rejects(createMetricframe({ threads: true }), /cannot instantiate the metricframe wasm module/);
    const mf = await createMetricframe();
    try {
      assert.equal(mf.build, 'single');
      assert.ok(mf.loadMesh(readMesh(path.join(examplesDir, 'cube.obj')), 'cube.obj').faces > 0);
    } finally {
      mf.dispose();
    }
    assert.ok(warnings.some((w) => /threaded wasm module did not start.*single-threaded/.test(w)), warnings.join('\n'));
  } finally {
    console.warn = warn;
    fs.writeFileSync(wasm, good);
  }
});

test('a missing .wasm is an Error naming the file', async () => {
  const { createMetricframe } = await import(pathToFileURL(path.join(root, 'wasm', 'metricframe.js')).href);
  await assert.rejects(createMetricframe({ wasmUrl: pathToFileURL(path.join(root, 'nope.wasm')).href }), /nope\.wasm/);
});
