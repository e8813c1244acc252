// The result panel's quad status (web/src/quad_status.js): which of clean / repaired / fallback /
// holes a quad report is, and the density it suggests after the solver's own finer grids.
import test from 'node:test';
import assert from 'node:assert/strict';
import { quadStatus } from '../../web/src/quad_status.js';

const base = { count: 100, pure_quad: true, manifold: true, closed: true, repairs: [], problems: [], repaired_regions: 0, repaired_quads: 0, density_retries: 0 };

test('a clean grid is "ok" and suggests nothing', () => {
  const s = quadStatus(base, 1000, 100);
  assert.equal(s.level, 'ok');
  assert.equal(s.suggestQuads, null);
  assert.match(s.title, /field-aligned/);
});

test('repair patches are "repaired", still field-aligned', () => {
  const s = quadStatus({ ...base, repairs: [{ kind: 'repaired_region', faces: [1, 2] }], repaired_regions: 1, repaired_quads: 12 }, 1000, 100);
  assert.equal(s.level, 'repaired');
  assert.match(s.detail, /12 quads in repair patches/);
});

test('patches over a large part of the surface are "coarse", with a finer density offered', () => {
  // dragon at the default density (24,984 faces → 4,997 quads asked): 15 patches, one of 12,332 faces.
  const repairs = [{ kind: 'repaired_region', count: 12332 }, { kind: 'repaired_region', count: 96 }];
  const s = quadStatus({ ...base, count: 1746, repairs, repaired_regions: 2, repaired_quads: 114, hausdorff_rel: 0.307 }, 24984, null);
  assert.equal(s.level, 'coarse');
  assert.match(s.title, /2 repair patches replace 12428 of 24984 faces, the largest 12332/);
  assert.match(s.detail, /30\.7 % of the diagonal/);
  assert.equal(s.suggestQuads, 10000);  // 4,997 × 2, two digits
  // At a tenth of the faces or less the patches are small: "repaired", nothing suggested.
  const small = quadStatus({ ...base, repairs: [{ kind: 'repaired_region', count: 100 }], repaired_regions: 1, repaired_quads: 9 }, 1000, null);
  assert.equal(small.level, 'repaired');
  assert.equal(small.suggestQuads, null);
});

test('"coarse" is the solver\'s rule: one patch over a tenth of the faces, not many small ones together', () => {
  // hele_shaw at the default density (5,355 faces): 35 patches, together 646 quads over 1,200 faces
  // (22 %), the largest 133 faces (2.5 %): each about a cell across, so "repaired".
  const many = Array.from({ length: 35 }, (_, i) => ({ kind: 'repaired_region', count: i === 0 ? 133 : 31 }));
  const s = quadStatus({ ...base, count: 4368, repairs: many, repaired_regions: 35, repaired_quads: 646 }, 5355, null);
  assert.equal(s.level, 'repaired');
  assert.equal(s.suggestQuads, null);
  // One patch just over a tenth: "coarse"; just under: "repaired".
  assert.equal(quadStatus({ ...base, repairs: [{ kind: 'repaired_region', count: 536 }] }, 5355, null).level, 'coarse');
  assert.equal(quadStatus({ ...base, repairs: [{ kind: 'repaired_region', count: 535 }] }, 5355, null).level, 'repaired');
});

test('a remeshed component is the fallback; the suggestion is one 2× step past the retries', () => {
  // fandisk's Fig. 8 report: 400 asked, two retries (800, 1600) → 3200.
  const q = { ...base, count: 43362, repaired_regions: 1, repaired_quads: 43362, density_retries: 2,
    repairs: [{ kind: 'remeshed_component', count: 14454, faces: [0], message: 'remeshed' }] };
  const s = quadStatus(q, 14454, 400);
  assert.equal(s.level, 'fallback');
  assert.match(s.title, /whole mesh remeshed, not field-aligned/);
  assert.match(s.detail, /tried up to 1600 quads/);
  assert.equal(s.suggestQuads, 3200);
  assert.ok(s.suggestQuads > 1600);
  // Part of the mesh: says how much. Without a density: the solver's default #F / 5.
  const part = quadStatus({ ...q, density_retries: 0, repairs: [{ kind: 'remeshed_component', count: 3000 }] }, 14454, null);
  assert.match(part.title, /3000 of 14454 faces/);
  assert.equal(part.suggestQuads, Math.round(14454 / 5 * 2 / 100) * 100);
});

test('holes or problems are "holes", with the problems quoted', () => {
  const s = quadStatus({ ...base, pure_quad: false, problems: [{ kind: 'repair_failed', message: 'a hole of 938 edges stays open' }] }, 5355, null);
  assert.equal(s.level, 'holes');
  assert.match(s.detail, /a hole of 938 edges stays open\./);
  assert.ok(s.suggestQuads > 0);
});

test('on a mesh refined for the parameterization the repair share is of the refined faces', () => {
  // plate_holes (1,252 input faces): refined to 9,724 faces, two patches counted there (1,507 and 1,508).
  const repairs = [{ kind: 'repaired_region', count: 1507 }, { kind: 'repaired_region', count: 1508 }];
  const q = { ...base, count: 989, repairs, repaired_regions: 2, repaired_quads: 104, refined_faces: 388, map_faces: 9724 };
  const s = quadStatus(q, 1252, null);
  assert.equal(s.level, 'coarse');  // 3,015 of 9,724 faces: over a tenth
  assert.match(s.title, /3015 of 9724 faces, the largest 1508/);
  const small = quadStatus({ ...q, repairs: [{ kind: 'repaired_region', count: 500 }] }, 1252, null);
  assert.equal(small.level, 'repaired');  // 500 of 9,724: small; against the 1,252 input faces it read as coarse
  assert.equal(quadStatus({ ...q, repairs: [{ kind: 'repaired_region', count: 500 }], map_faces: undefined }, 1252, null).level, 'coarse');
});

test('curve stretches snapped onto quad edges are said, without calling a clean grid unclean', () => {
  const clean = quadStatus({ ...base, curves: 4, curve_gaps: 0, curve_snapped_stretches: 2, curve_snapped_vertices: 5 }, 1000, 100);
  assert.equal(clean.level, 'ok');
  assert.equal(clean.title, quadStatus(base, 1000, 100).title);
  assert.match(clean.detail, /2 stretches of feature curves were brought onto quad edges by moving 5 quad vertices onto them\./);
  const one = quadStatus({ ...base, curves: 4, curve_gaps: 1, curves_with_gaps: 1, curve_gap_edges: 2, curve_snapped_stretches: 1, curve_snapped_vertices: 1 }, 1000, 100);
  assert.match(one.detail, /1 stretch of feature curve was brought onto quad edges by moving 1 quad vertex onto it\. 1 stretch of 1 feature or boundary curve/);
  assert.doesNotMatch(quadStatus({ ...base, curve_snapped_stretches: 0 }, 1000, 100).detail, /brought onto/);
});

test('curves off the quad edges are said, on any level; a clean grid is then not called clean', () => {
  const gaps = { curves: 35, curve_gaps: 11, curves_with_gaps: 9, curve_gap_edges: 53, curve_gap_length_pct: 0.84 };
  const ok = quadStatus({ ...base, ...gaps }, 1000, 100);
  assert.equal(ok.level, 'ok');
  assert.doesNotMatch(ok.title, /clean/);
  assert.match(ok.detail, /11 stretches of 9 feature or boundary curves \(53 input edges, 0\.8 % of their length\) are not on quad edges/);
  const repaired = quadStatus({ ...base, ...gaps, repairs: [{ kind: 'repaired_region', faces: [1] }], repaired_regions: 1, repaired_quads: 4 }, 1000, 100);
  assert.equal(repaired.level, 'repaired');
  assert.match(repaired.detail, /4 quads in repair patches.*11 stretches/);
  const one = quadStatus({ ...base, curves: 4, curve_gaps: 1, curves_with_gaps: 1, curve_gap_edges: 2, curve_gap_length_pct: 25 }, 1000, 100);
  assert.match(one.detail, /1 stretch of 1 feature or boundary curve \(2 input edges, 25 % of their length\) is not on quad edges: the quads cut across it/);
  const why = quadStatus({ ...base, ...gaps, curve_gap_edges_by_cause: { freed: 32, dropped: 1, repair: 6, grid: 14 } }, 1000, 100);
  assert.match(why.detail, /\(edges 32 freed where pinning the curve folded the map .*; 1 left off because .*; 6 beside repair patches .*; 14 where the grid misses a corner or cuts across\)\./);
  const onlyRepair = quadStatus({ ...base, ...gaps, curve_gap_edges_by_cause: { freed: 0, dropped: 0, repair: 53, grid: 0 } }, 1000, 100);
  assert.match(onlyRepair.detail, /\(edges 53 beside repair patches \(a finer density usually helps\)\)\./);
  const none = quadStatus({ ...base, curves: 4, curve_gaps: 0, curves_with_gaps: 0, curve_gap_edges: 0 }, 1000, 100);
  assert.equal(none.title, quadStatus(base, 1000, 100).title);
  assert.doesNotMatch(none.detail, /not on quad edges/);
});

test('curves off the quad edges suggest a finer grid; a grid with every curve on quad edges does not', () => {
  // bob_small at its default (500 faces: 100 quads asked, one retry at 200): 6 edges off.
  const bob = { ...base, density_retries: 1, curves: 16, curve_gaps: 3, curves_with_gaps: 3, curve_gap_edges: 6, curve_gap_length_pct: 29.5,
    curve_gap_edges_by_cause: { freed: 6, dropped: 0, repair: 0, grid: 0 } };
  const s = quadStatus(bob, 500, null);
  assert.equal(s.level, 'ok');
  assert.equal(s.suggestQuads, 400);  // 100 × 2², one step past the retry
  assert.match(s.detail, /A finer grid may put more of them on quad edges\.$/);
  assert.equal(quadStatus(bob, 500, 400).suggestQuads, 1600);  // asked 400 (its retry made it 800): the next step
  const repaired = quadStatus({ ...bob, repairs: [{ kind: 'repaired_region', count: 3 }], repaired_regions: 1, repaired_quads: 2 }, 500, null);
  assert.equal(repaired.level, 'repaired');
  assert.equal(repaired.suggestQuads, 400);
  const clean = quadStatus({ ...bob, curve_gaps: 0, curves_with_gaps: 0, curve_gap_edges: 0 }, 500, null);
  assert.equal(clean.suggestQuads, null);
  assert.doesNotMatch(clean.detail, /finer grid/);
  // The fallback's own suggestion, and its own words, stand.
  const fallback = quadStatus({ ...bob, repairs: [{ kind: 'remeshed_component', count: 500 }] }, 500, null);
  assert.equal(fallback.suggestQuads, 400);
  assert.doesNotMatch(fallback.detail, /may put more of them/);
  assert.equal('finer' in s, false);  // gridStatus's own field stays inside
});
