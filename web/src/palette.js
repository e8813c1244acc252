// The colours of everything the viewer draws with a fixed colour, in one place, and the legend of the
// layers that use them (layerLegend). The heatmaps' ramps (numbers → colour) are views.js's
// divergingColor / sequentialColor; singularity colours by index are here.
//
// Picked so that layers shown together stay apart: tests/web/palette.test.js checks that the
// constraint colours (selection included) and the quad repairs / problems colours differ from each
// other, and the latter from the heatmap ramps, by at least ΔE*ab 25 in CIELAB (also as the
// translucent patches look on the surface). The repairs were amber (#f59f00), ΔE 10 from the brush's
// orange, and the selection orange (#ff7f0e), ΔE 13 from it: neither could be told apart.
// Plain numbers (0xRRGGBB), no three.js: the node tests import this file.

export const kPalette = Object.freeze({
  surface: 0xd9d4c7,         // the mesh, plain
  wire: 0x2b2b2b,            // its wireframe
  direction: 0xc2187a,       // a direction constraint's arrow, and a frame's d₁
  frameSecond: 0x6741d9,     // a frame's d₂
  selected: 0xf783ac,        // the selected constraint, any kind (was orange #ff7f0e: ΔE 13 from scaleUp)
  preview: 0x8e44ad,         // what a tool is drawing
  handle: 0xffffff,          // the selected curve's point handles
  handleSelected: 0x6741d9,  // …the selected point
  scaleUp: 0xf08c00,         // a scale region with s ≥ 1 (larger quads)
  scaleDown: 0x1c7ed6,       // a scale region with s < 1 (smaller quads)
  curve: 0x2b8a3e,           // a sketched curve
  feature: 0xd9480f,         // detected feature / boundary curves
  glyphU: 0x1f2d3a,          // frame glyphs and streamlines: the first direction (u)
  glyphV: 0x2f7a52,          // …the second direction (v)
  ellipse: 0x7b2cbf,         // the metric's unit ellipses
  quadLine: 0x0b3d91,        // quad mesh edges
  quadSolid: 0xb9cde8,       // the quads-only view's faces
  quadRepaired: 0x94d82d,    // input faces under a patch the quad repair made (not the field's grid)
  quadProblem: 0x212529,     // input faces where the quad mesh is still wrong (a reported problem)
  quadCurveGap: 0xff00ee,    // stretches of feature / boundary curve the quads do not follow (quads.curve_gap_polylines)
});

// Opacity of the translucent face patches (scale regions, quad repairs / problems) over the surface.
export const kPatchOpacity = Object.freeze({ scale: 0.35, selected: 0.55, quadRepaired: 0.6, quadProblem: 0.7 });

// Singularities by index k (units 1/N): warm for positive, cool for negative, darker for |k| > 2.
// k = 2 was the brush's orange (#f08c00, ΔE 0 from scaleUp): a +1/2 sphere on an s ≥ 1 region vanished;
// k = −1 was #2a62d8, ΔE 24.6 from the s < 1 region's blue. palette.test.js checks them against the patches.
export const kIndexColors = Object.freeze({ 1: '#e0302a', 2: '#ffe066', '-1': '#4c6ef5', '-2': '#00a3b4' });
export const kIndexColorsBeyond = Object.freeze({ positive: '#8c1a6a', negative: '#3a2a8c' });

export const cssHex = (c) => `#${c.toString(16).padStart(6, '0')}`;

// The legend of the layers drawn with palette colours: one row {color (CSS), label, layer} per colour
// in use and visible. `what` says what exists: {kinds: Set of constraint kinds with scaleUp/scaleDown
// for regions, selected: bool, field: bool, symmetry N, ellipses, quads, features, repaired, problems,
// curveGaps: bools} and `visibility` is the Viewer's (kDefaultVisibility keys).
export function layerLegend(what, visibility) {
  const v = visibility || {};
  const rows = [];
  const add = (color, label, layer) => rows.push({ color: cssHex(color), label, layer });
  const quadOnly = v.quadOnly && what.quads;
  if (v.constraints && !quadOnly) {
    const k = what.kinds || new Set();
    if (k.has('direction') || k.has('frame')) add(kPalette.direction, k.has('frame') ? 'direction / frame d₁' : 'direction', 'constraints');
    if (k.has('frame')) add(kPalette.frameSecond, 'frame d₂', 'constraints');
    if (k.has('scaleUp')) add(kPalette.scaleUp, 'scale region, s ≥ 1', 'constraints');
    if (k.has('scaleDown')) add(kPalette.scaleDown, 'scale region, s < 1', 'constraints');
    if (k.has('curve')) add(kPalette.curve, 'curve', 'constraints');
    if (what.selected) add(kPalette.selected, 'selected', 'constraints');
  }
  if (what.field && !quadOnly && (v.glyphs || v.streamlines)) {
    // Glyph arms alternate colours for N = 4 only (u, v, −u, −v); streamlines trace two families for N > 2.
    const N = what.symmetry || 4;
    const two = (v.glyphs && N === 4) || (v.streamlines && N > 2);
    const layer = v.glyphs ? 'glyphs' : 'streamlines';
    add(kPalette.glyphU, two ? 'field: 1st direction' : 'field direction', layer);
    if (two) add(kPalette.glyphV, 'field: 2nd direction', layer);
  }
  if (what.ellipses && v.ellipses && !quadOnly) add(kPalette.ellipse, 'metric unit ellipses', 'ellipses');
  if (what.features && v.features) add(kPalette.feature, 'feature curves', 'features');
  if (what.quads && (v.quads || v.quadOnly)) add(kPalette.quadLine, 'quad edges', v.quadOnly ? 'quadOnly' : 'quads');
  if (what.repaired && v.quadIssues) add(kPalette.quadRepaired, 'quad repair patch', 'quadIssues');
  if (what.problems && v.quadIssues) add(kPalette.quadProblem, 'quad problem', 'quadIssues');
  if (what.curveGaps && v.quadIssues) add(kPalette.quadCurveGap, 'curve off the quad edges', 'quadIssues');
  return rows;
}
