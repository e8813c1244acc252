// `metricframe solve --progress`: the stages' progress on stderr, a line per update, in pipeline
// order; stdout is the same as without it; and with stderr not a terminal and no --progress,
// stderr stays empty (scripts and the bad-input catalogue read one line there).
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { bobSmall as mesh, runCli as run } from './cli_run.js';

// The summary lines end with the wall time, which differs between two runs.
const withoutTimes = (text) => text.replace(/, [0-9.]+ s$/gm, '');

test('solve --progress reports every stage in order on stderr and leaves stdout alone', async () => {
  const args = ['solve', mesh, '--auto', 'curvature,features,boundary', '--quads'];
  const [plain, withProgress, quiet] = await Promise.all([run(args), run([...args, '--progress']), run([...args, '--quiet'])]);
  for (const r of [plain, withProgress, quiet]) assert.equal(r.code, 0, r.stderr);
  assert.equal(plain.stderr, '', 'stderr is not a terminal and no --progress: nothing there');
  assert.equal(quiet.stderr, '');
  assert.equal(withoutTimes(withProgress.stdout), withoutTimes(plain.stdout));

  const lines = withProgress.stderr.split('\n').filter((l) => l.length > 0);
  const format = /^metricframe: \[ *([0-9.]+) s\] (\S+) +([0-9]+)% {2}(.*)$/;
  const stages = [];
  let lastTime = 0;
  for (const line of lines) {
    const m = format.exec(line);
    assert.ok(m, `progress line "${line}" has the documented form`);
    const t = Number(m[1]);
    assert.ok(t >= lastTime, `times never go back (${t} after ${lastTime})`);
    lastTime = t;
    assert.ok(Number(m[3]) >= 0 && Number(m[3]) <= 100);
    if (stages[stages.length - 1] !== m[2]) stages.push(m[2]);
  }
  // A finer-grid retry goes back to the parameterization, so compare first appearances.
  const order = ['constraints', 'metric', 'connection', 'field', 'parameterization', 'quads'];
  const firsts = order.map((s) => stages.indexOf(s));
  assert.ok(firsts.every((i) => i >= 0), `every stage reported: ${stages.join(', ')}`);
  assert.deepEqual([...firsts].sort((a, b) => a - b), firsts, `stages in pipeline order: ${stages.join(', ')}`);
});
