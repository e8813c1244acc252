// The bad-input catalogue (bad_input_catalogue.js, docs/bad-input.md) through the native CLI:
// `metricframe info` and `metricframe solve` on each generated file. A refused input exits 2 with
// exactly one line on stderr, "metricframe: <file>: <reason>", the reason naming the problem; a
// repaired input exits 0 and lists the repair; no input crashes (exit 3 or a signal), hangs, or
// allocates for what a header claims (every run is under a 512 MiB address-space limit).
// The CLI is MF_NATIVE_BUILD/metricframe (default build/native/metricframe).
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { fileURLToPath } from 'node:url';

import { designCases, meshCases, solvableCases, tet, writeObj } from './bad_input_catalogue.js';

const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const buildDir = path.resolve(process.env.MF_NATIVE_BUILD ?? path.join(repoDir, 'build', 'native'));
const cli = path.join(buildDir, 'metricframe');
const messyDir = path.resolve(repoDir, '..', 'shared', 'meshes', 'messy');

// 512 MiB of address space: a normal run of these tiny inputs needs ~30 MiB; allocating for a lying
// header's 2^31 elements (≥ 12 GiB) would throw bad_alloc → exit 3 and fail the case.
const kAddressSpaceKiB = 512 * 1024;
// A generous bound for one run on a loaded 2-core machine; a tiny input takes ~0.1 s.
const kTimeoutMs = 20000;

function run(args) {
  return new Promise((resolve) => {
    const t0 = Date.now();
    execFile('bash', ['-c', `ulimit -v ${kAddressSpaceKiB}; exec "$0" "$@"`, cli, ...args],
      { encoding: 'utf8', timeout: kTimeoutMs },
      (error, stdout, stderr) => {
        resolve({ code: error ? (error.code ?? null) : 0, signal: error?.signal ?? null, stdout, stderr,
                  ms: Date.now() - t0, killed: error?.killed ?? false });
      });
  });
}

// Exit 2, nothing on stdout, one line on stderr naming `file`, whose reason matches `reason`.
function assertRefused(r, file, reason) {
  assert.equal(r.signal, null, `crashed with ${r.signal}`);
  assert.equal(r.code, 2, `exit code ${r.code}, stderr: ${r.stderr}`);
  const lines = r.stderr.split('\n').filter((l) => l.length > 0);
  assert.equal(lines.length, 1, `one line on stderr, got: ${JSON.stringify(r.stderr)}`);
  const prefix = `metricframe: ${file}: `;
  assert.ok(lines[0].startsWith(prefix), `"${lines[0]}" starts with "${prefix}"`);
  const why = lines[0].slice(prefix.length);
  assert.match(why, /^[\x20-\x7e]+$/, 'printable ASCII only: no input byte reaches the terminal raw');
  assert.match(why, reason);
  return why;
}

let dir;
before(() => {
  assert.ok(fs.existsSync(cli), `${cli} is missing: build it (cmake --build build/native --target metricframe) or set MF_NATIVE_BUILD`);
  dir = fs.mkdtempSync(path.join(os.tmpdir(), 'mf-bad-input-'));
});
after(() => fs.rmSync(dir, { recursive: true, force: true }));

const write = (name, bytes) => {
  const f = path.join(dir, name);
  fs.writeFileSync(f, bytes);
  return f;
};

// The runs are tiny (a few ms of CPU each) and mostly wait on process start-up: run cases side by side.
const parallel = { concurrency: 8 };

describe('metricframe info / solve on bad meshes', parallel, () => {
  for (const c of meshCases()) {
    test(`${c.id}: ${c.why}`, async () => {
      const f = write(c.name, c.bytes);
      const [info, solve] = await Promise.all([run(['info', f]), run(['solve', f])]);
      if (c.refused) {
        const why = assertRefused(info, f, c.refused);
        assert.equal(info.stdout, '', 'a refused mesh prints nothing on stdout');
        // solve refuses the same mesh with the same reason
        assert.equal(assertRefused(solve, f, c.refused), why);
        if (c.lying) assert.ok(info.ms < 5000, `a lying header is refused quickly (${info.ms} ms)`);
      } else {
        assert.equal(info.code, 0, info.stderr);
        assert.match(info.stdout, new RegExp(`repaired ${c.repaired}: `), 'the repair is listed');
        assert.equal(solve.code, 0, `the repaired mesh solves: ${solve.stderr}`);
      }
    });
  }

  test('info --json still exits 2 on a refused mesh and lists the problem with its kind', async () => {
    const c = meshCases().find((x) => x.id === 'nonmanifold_edge');
    const f = write(c.name, c.bytes);
    const r = await run(['info', f, '--json']);
    assertRefused(r, f, c.refused);
    const report = JSON.parse(r.stdout);
    assert.equal(report.problems[0].kind, 'nonmanifold_edge');
    assert.deepEqual(report.problems[0].where, [0, 1], 'the edge 0–1, by its vertices');
  });

  test('../shared/meshes/messy (when present): non-manifold and non-orientable are refused', async (t) => {
    const files = fs.existsSync(messyDir) ? fs.readdirSync(messyDir).filter((x) => /\.(obj|off|ply|stl)$/.test(x)) : [];
    t.diagnostic(`${files.length} messy mesh(es)${files.length ? '' : ' (../shared/meshes/messy absent: the generated equivalents above cover these kinds)'}`);
    for (const name of files) {
      const f = path.join(messyDir, name);
      const expected = /moebius/.test(name) ? /^nonorientable: / : /^(nonmanifold_edge|nonmanifold_vertex|nonorientable): /;
      assertRefused(await run(['info', f]), f, expected);
      assertRefused(await run(['solve', f]), f, expected);
    }
  });

  test('a file that does not exist, and a directory, are refused with one line', async () => {
    const missing = path.join(dir, 'nope.obj');
    assertRefused(await run(['info', missing]), missing, /\S/);
    assertRefused(await run(['info', dir]), dir, /\S/);
  });
});

// Every number in a JSON value, any depth.
function numbers(v, out = []) {
  if (typeof v === 'number') out.push(v);
  else if (v && typeof v === 'object') Object.values(v).forEach((x) => numbers(x, out));
  return out;
}

describe('metricframe solve on hard but valid meshes: finite frames, χ from the indices', parallel, () => {
  for (const c of solvableCases()) {
    for (const auto of [null, 'curvature']) {
      test(`${c.id}${auto ? ' --auto ' + auto : ''}: ${c.why}`, async () => {
        const f = write(c.name, c.bytes);
        const field = path.join(dir, `${c.id}-${auto}.field.json`), report = path.join(dir, `${c.id}-${auto}.report.json`);
        const r = await run(['solve', f, '--out-field', field, '--report', report, ...(auto ? ['--auto', auto] : [])]);
        assert.equal(r.code, 0, r.stderr);
        const F = JSON.parse(fs.readFileSync(field, 'utf8'));
        const R = JSON.parse(fs.readFileSync(report, 'utf8'));
        assert.equal(F.faces, c.faces);
        assert.equal(R.mesh.components, c.components);
        // Poincaré–Hopf: Σ index / N = χ, exactly (indices are integers in units of 1/N)
        assert.equal(F.index_sum, c.chi);
        const bad = numbers(F.vectors).concat(numbers(F.metric)).filter((x) => !Number.isFinite(x));
        assert.equal(bad.length, 0, 'every frame vector and metric entry is finite');
        // unit frame vectors in the Euclidean metric (DESIGN.md: F_tᵀ g F_t = I); float32-free JSON → 1e-9
        if (!auto) for (const L of F.lengths) for (const l of L) assert.ok(Math.abs(l - 1) < 1e-9, `|v| = ${l}`);
      });
    }
  }
});

describe('metricframe solve --design on bad design files', parallel, () => {
  let mesh;
  before(() => { mesh = write('tet.obj', writeObj(tet)); });
  for (const c of designCases()) {
    test(`${c.id}: ${c.why}`, async () => {
      const f = write(`${c.id}.json`, c.text);
      const r = await run(['solve', mesh, '--design', f]);
      assert.equal(r.signal, null);
      assert.equal(r.code, 2, r.stderr);
      const lines = r.stderr.split('\n').filter((l) => l.length > 0);
      assert.equal(lines.length, 1, JSON.stringify(r.stderr));
      // The design's problems name the design file; those found once the mesh is known (conflicts,
      // what the metric cannot meet) name the mesh with the design.
      assert.ok(lines[0].startsWith(`metricframe: ${f}: `) || lines[0].startsWith(`metricframe: ${mesh} with ${f}: `), lines[0]);
      assert.match(lines[0], c.refused);
    });
  }

  test('bad command-line values are refused with one line', async () => {
    for (const [args, reason] of [[['--symmetry', '0'], /--symmetry/], [['--symmetry', 'x'], /--symmetry/],
                                  [['--auto', 'wrong'], /--auto.*wrong/], [['--quad-size', 'nan'], /--quad-size/],
                                  [['--target-quads', '-3'], /--target-quads/], [['--bogus'], /--bogus/]]) {
      const r = await run(['solve', mesh, ...args]);
      assert.equal(r.code, 2, `${args}: ${r.stderr}`);
      assert.equal(r.stderr.trim().split('\n').length, 1);
      assert.match(r.stderr, reason);
    }
  });
});
