// The bad-input catalogue (tests/cli/bad_input_catalogue.js, docs/bad-input.md) through the wasm JS
// API: every refused mesh throws an Error whose message names the problem (the same reason the CLI
// prints), with code "invalid_input" and the mesh report (problems, where); a repaired mesh loads
// and lists the repair; bad designs throw an Error naming the field. After every refusal the same
// instance still loads and solves a good mesh (a refusal leaves no broken state behind).
import assert from 'node:assert/strict';
import { before, describe, test } from 'node:test';

import { designCases, meshCases, solvableCases, tet, writeObj } from '../cli/bad_input_catalogue.js';
import { createInstance } from './helpers.js';

const goodTet = () => new TextEncoder().encode(writeObj(tet));
const design = (extra = {}) => ({ format: 'metricframe-design', version: 1, ...extra });

let mf;
before(async () => {
  mf = await createInstance();
});

describe('loadMesh refuses or repairs each catalogued bad mesh', () => {
  for (const c of meshCases()) {
    test(`${c.id}: ${c.why}`, () => {
      if (c.refused) {
        assert.throws(() => mf.loadMesh(c.bytes.slice(), c.name), (e) => {
          assert.ok(e instanceof Error);
          assert.equal(e.code, 'invalid_input', e.message);
          assert.match(e.message, c.refused);
          assert.ok(!e.message.includes('\n'), 'one line');
          assert.ok(Array.isArray(e.report?.problems) && e.report.problems.length > 0, 'the report lists the problem');
          assert.ok(e.message.startsWith(`${e.report.problems[0].kind}: `), 'the message starts with the kind');
          return true;
        });
      } else {
        const r = mf.loadMesh(c.bytes.slice(), c.name);
        assert.ok(r.report.repairs.some((x) => x.kind === c.repaired), JSON.stringify(r.report.repairs));
        assert.equal(r.indices.length, 3 * r.faces);
        assert.ok(r.positions.every(Number.isFinite));
      }
      // the instance is still sound
      assert.equal(mf.loadMesh(goodTet(), 'tet.obj').faces, 4);
    });
  }
});

describe('solve on hard but valid meshes gives finite frames and Σ index = N·χ', () => {
  for (const c of solvableCases()) {
    for (const autos of [undefined, { curvature: true }]) {
      test(`${c.id}${autos ? ' with auto curvature' : ''}: ${c.why}`, () => {
        const m = mf.loadMesh(c.bytes.slice(), c.name);
        assert.equal(m.faces, c.faces);
        assert.equal(m.report.mesh.components, c.components);
        const r = mf.solve(design(autos ? { auto: autos } : {}), { metric: true });
        assert.ok(r.vectors.every(Number.isFinite), 'every frame vector is finite');
        assert.equal(r.indexSum, r.symmetry * c.chi);
      });
    }
  }
});

// Design files as the page reads them: JSON.parse'd objects. Cases that only exist as text (malformed
// JSON, NaN literals, duplicate keys, overflowing numbers) cannot reach the object API: JSON.parse
// refuses them in the page, or silently keeps one of two duplicate keys), marked textOnly, are
// covered by the CLI catalogue and the C++ parser's tests.
describe('solve refuses each catalogued bad design with an Error naming the field', () => {
  before(() => mf.loadMesh(goodTet(), 'tet.obj'));
  for (const c of designCases().filter((x) => !x.textOnly)) {
    test(`${c.id}: ${c.why}`, () => {
      assert.throws(() => mf.solve(JSON.parse(c.text), { metric: true }), (e) => {
        assert.ok(e instanceof Error);
        assert.equal(e.code, 'invalid_input', e.message);
        assert.match(e.message, c.refused);
        return true;
      });
      assert.ok(mf.solve(design(), { metric: false }).vectors.length > 0, 'the next solve works');
    });
  }

  test('non-finite numbers in a design object (NaN, Infinity) are refused naming the field', () => {
    for (const x of [NaN, Infinity, -Infinity]) {
      assert.throws(() => mf.solve(design({ parameters: { w_s: x } })), (e) => /parameters\.w_s/.test(e.message));
      assert.throws(() => mf.solve(design({ directions: [{ face: 0, direction: [x, 0, 0] }] })), /directions\[0\]\.direction/);
    }
  });

  test('wrong argument types are TypeErrors', () => {
    assert.throws(() => mf.solve('{"format": "metricframe-design", "version": 1}'), TypeError);
    assert.throws(() => mf.solve([design()]), TypeError);
    assert.throws(() => mf.solve(design(), 'metric'), TypeError);
    assert.throws(() => mf.loadMesh(new ArrayBuffer(4), 'x.obj'), TypeError);
    assert.throws(() => mf.loadMesh(goodTet(), ''), TypeError);
  });
});
