// The quad mesh's state in words, for the result panel (a pure function of the report's `quads`
// section, DESIGN.md): a clean field-aligned grid, a grid with small repair patches, one whose patches
// replace a large part of the surface, the fallback remesh
// (triangles split into quads: valid, but not the field's grid), or holes / problems left — and for
// the last three, or where curves are off the quad edges, a finer density to try.

const kAutoQuadsFacesPerQuad = 5;   // the solver's default density: #quads ≈ #faces / 5, at least 100
const kAutoQuadsMin = 100;          //   (ParameterizeOptions default_faces_per_quad, default_min_quads)
const kQuadRetryFactor = 2;         // the solver retries a failed or coarse grid with 2× the quads (quadrangulate.cpp)
// A repair patch over more than this share of the faces is not "small": a patch is filled from its
// hole's loop, so over a large region its quads are far coarser than the grid (dragon at the default
// density: one patch of 92 quads over 12,332 of 24,984 faces, the head flattened, Hausdorff 31 % of
// the diagonal). Then the panel says so and offers a finer density. The rule is the solver's own
// (quadrangulate.cpp, kCoarseRepairFraction: the largest single patch, the one it retries on): many
// small patches together (hele_shaw's 35 in its narrow necks, each under 1 % of the faces) stay
// "repaired", since each is about a grid cell or two across.
const kSmallRepairShare = 0.1;

// The quad mesh's state for the result panel: {level 'ok' | 'repaired' | 'coarse' | 'fallback' | 'holes', title,
// detail, suggestQuads (a finer density to try, or null)}. The solver already retried finer grids
// (×2 each, density_retries times) before it fell back; the suggestion goes one step past those.
// A clean or repaired grid with curves off the quad edges gets the suggestion too: a finer grid has
// the room for curves shorter or narrower than a cell, and for corners it missed (bob_small, its
// creases 1–3 edges long: 181 quads leave 6 edges off, 363 leave 1, 741 none). It does not always
// help where the field turns against a curve (fandisk: 3.5 % of the length off at 5k quads, 4.6 % at 20k).
export function quadStatus(q, faceCount, targetQuads) {
  const { finer, ...st } = gridStatus(q, faceCount, targetQuads);
  const note = curveNote(q);
  const snapped = snapNote(q);
  const detail = [st.detail, snapped, note].filter(Boolean).join(' ');
  if (!note) return { ...st, detail };
  return {
    ...st,
    title: st.level === 'ok' ? 'field-aligned grid, curves left in places' : st.title,
    detail: st.suggestQuads ? detail : `${detail} A finer grid may put more of them on quad edges.`,
    suggestQuads: st.suggestQuads ?? finer,
  };
}

// Curve stretches the solver moved quad vertices onto after extraction (quads.curve_snapped_*,
// core/quads/snap_to_curves.h), or ''.
function snapNote(q) {
  const n = Number.isInteger(q.curve_snapped_stretches) ? q.curve_snapped_stretches : 0;
  if (n <= 0) return '';
  const v = Number.isInteger(q.curve_snapped_vertices) ? q.curve_snapped_vertices : 0;
  return `${n} stretch${n > 1 ? 'es' : ''} of feature curve${n > 1 ? 's were' : ' was'} brought onto quad edges by moving ` +
    `${v} quad vert${v === 1 ? 'ex' : 'ices'} onto ${n > 1 ? 'them' : 'it'}.`;
}

// Feature and boundary curves the quads do not follow everywhere (quads.curve_gaps, measured on the
// output: core/quads/curve_coverage.h), or '' when every curve is on quad edges.
function curveNote(q) {
  const gaps = Number.isInteger(q.curve_gaps) ? q.curve_gaps : 0;
  if (gaps <= 0) return '';
  const curves = Number.isInteger(q.curves_with_gaps) ? q.curves_with_gaps : gaps;
  const pct = Number.isFinite(q.curve_gap_length_pct) ? `, ${q.curve_gap_length_pct < 1 ? q.curve_gap_length_pct.toFixed(1) : Math.round(q.curve_gap_length_pct)} % of their length` : '';
  const edges = Number.isInteger(q.curve_gap_edges) ? ` (${q.curve_gap_edges} input edges${pct})` : '';
  const by = q.curve_gap_edges_by_cause || {};
  const causes = [[by.freed, 'freed where pinning the curve folded the map (the field turns against the curve there)'],
    [by.dropped, 'left off because they would collapse a triangle with two curve edges'],
    [by.repair, 'beside repair patches (a finer density usually helps)'],
    [by.grid, 'where the grid misses a corner or cuts across']]
    .filter(([n]) => Number.isInteger(n) && n > 0).map(([n, what]) => `${n} ${what}`);
  return `${gaps} stretch${gaps > 1 ? 'es' : ''} of ${curves} feature or boundary curve${curves > 1 ? 's' : ''}${edges} ` +
    `${gaps > 1 ? 'are' : 'is'} not on quad edges: the quads cut across ${curves > 1 ? 'them' : 'it'} there` +
    (causes.length ? ` (edges ${causes.join('; ')}).` : '.');
}

// The grid's level, and as `finer` the density one step past those tried (for quadStatus).
function gridStatus(q, faceCount, targetQuads) {
  const repairs = Array.isArray(q.repairs) ? q.repairs : [];
  const problems = Array.isArray(q.problems) ? q.problems : [];
  const remeshed = repairs.filter((r) => r.kind === 'remeshed_component');
  const target = Number.isInteger(targetQuads) && targetQuads > 0 ? targetQuads : Math.max(kAutoQuadsMin, Math.round(faceCount / kAutoQuadsFacesPerQuad));
  const retries = Number.isInteger(q.density_retries) ? q.density_retries : 0;
  const tried = Math.round(target * kQuadRetryFactor ** retries);
  const suggest = roundNice(target * kQuadRetryFactor ** (retries + 1));
  // Repair and remesh counts are faces of the mesh the map was computed on: the input, or its
  // refinement for the parameterization (quads.map_faces, when the input had long slivers).
  const countedFaces = Number.isInteger(q.map_faces) && q.map_faces > 0 ? q.map_faces : faceCount;
  const flags = `${q.pure_quad ? 'pure' : 'not pure'}, ${q.manifold ? 'manifold' : 'not manifold'}${q.closed ? ', closed' : ''}`;
  if (problems.length || !q.pure_quad || !q.manifold) {
    return { finer: suggest, level: 'holes', title: 'not clean — holes or problems remain (charcoal)', suggestQuads: suggest,
      detail: `${q.count} quads, ${flags}. ${problems.map((p) => sentence(p.message)).join(' ')} Try another density (the solver tried up to ${tried} quads), or move constraints off the feature curves.`.trim() };
  }
  if (remeshed.length) {
    const faces = remeshed.reduce((t, r) => t + (r.count || 0), 0);
    const all = faces >= countedFaces;
    return { finer: suggest, level: 'fallback', title: `fallback — ${all ? 'the whole mesh' : `${faces} of ${countedFaces} faces`} remeshed, not field-aligned`, suggestQuads: suggest,
      detail: `The map had no valid grid quad left${all ? '' : ' there'}, so each triangle was split into 3 quads (${q.count} quads, ${flags}); ` +
        `it does not follow the field. The solver tried up to ${tried} quads${retries ? ` (${retries} finer grid${retries > 1 ? 's' : ''})` : ''}: ` +
        'try a finer density, or fewer or gentler constraints near the feature curves.' };
  }
  const patchSizes = repairs.filter((r) => r.kind === 'repaired_region').map((r) => r.count || 0);
  const patchFaces = patchSizes.reduce((t, n) => t + n, 0);
  const largestPatch = patchSizes.reduce((m, n) => Math.max(m, n), 0);
  if (repairs.length && largestPatch > kSmallRepairShare * countedFaces) {
    const far = Number.isFinite(q.hausdorff_rel) ? ` The quads are up to ${(100 * q.hausdorff_rel).toFixed(1)} % of the diagonal away from the input.` : '';
    const which = patchSizes.length > 1 ? `${patchSizes.length} repair patches replace ${patchFaces} of ${countedFaces} faces, the largest ${largestPatch}`
      : `a repair patch replaces ${patchFaces} of ${countedFaces} faces`;
    return { finer: suggest, level: 'coarse', title: `field-aligned in part — ${which} (lime)`, suggestQuads: suggest,
      detail: `${q.count} quads, ${flags}; the ${q.repaired_quads} quads of the patches are coarser than the grid there.${far} ` +
        `The solver tried up to ${tried} quads: a finer density usually shrinks the patches.` };
  }
  if (repairs.length) {
    return { finer: suggest, level: 'repaired', title: `field-aligned, ${q.repaired_regions || repairs.length} small repair${(q.repaired_regions || repairs.length) > 1 ? 's' : ''} (lime)`, suggestQuads: null,
      detail: `${q.count} quads, ${flags}; ${q.repaired_quads} quads in repair patches, the rest is the field's grid.` };
  }
  return { finer: suggest, level: 'ok', title: 'field-aligned grid, clean', suggestQuads: null, detail: `${q.count} quads, ${flags}.` };
}
// Two significant digits.
function roundNice(x) { const p = 10 ** Math.max(0, Math.floor(Math.log10(x)) - 1); return Math.round(x / p) * p; }

function sentence(text) { return /[.!?]$/.test(text) ? text : `${text}.`; }
