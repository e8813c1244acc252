// `metricframe solve --no-snap-curves`: the quads as the map put them. On bob_small's automatic
// design the snap (core/quads/snap_to_curves.h) closes crease stretches; without it the same quads
// have more curve gaps, the report says no stretch was snapped and stdout has no line about it.
import assert from 'node:assert/strict';
import fs from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { test } from 'node:test';

import { bobSmall as mesh, runCli as run } from './cli_run.js';

test('solve --no-snap-curves leaves the quads where the map put them', async () => {
  const dir = await fs.mkdtemp(path.join(os.tmpdir(), 'mf-snap-'));
  try {
    const args = ['solve', mesh, '--auto', 'curvature,features,boundary', '--quads'];
    const [snapped, raw] = await Promise.all([run([...args, '--report', path.join(dir, 'snapped.json')]),
      run([...args, '--no-snap-curves', '--report', path.join(dir, 'raw.json')])]);
    assert.equal(snapped.code, 0, snapped.stderr);
    assert.equal(raw.code, 0, raw.stderr);
    const qs = JSON.parse(await fs.readFile(path.join(dir, 'snapped.json'), 'utf8')).quads;
    const qr = JSON.parse(await fs.readFile(path.join(dir, 'raw.json'), 'utf8')).quads;
    assert.ok(qs.curve_snapped_stretches > 0);
    assert.equal(qr.curve_snapped_stretches, 0);
    assert.equal(qr.curve_snapped_vertices, 0);
    assert.equal(qr.count, qs.count);
    assert.ok(qr.curve_gap_edges > qs.curve_gap_edges, `${qr.curve_gap_edges} > ${qs.curve_gap_edges}`);
    assert.match(snapped.stdout, /curve stretch(es)? brought onto quad edges after extraction, [0-9]+ quad vert(ex|ices) moved onto/);
    assert.doesNotMatch(raw.stdout, /brought onto quad edges/);
  } finally {
    await fs.rm(dir, { recursive: true, force: true });
  }
});
