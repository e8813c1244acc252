// The palette (web/src/palette.js): colours shown together can be told apart, and the layer legend
// lists exactly the colours drawn.
//
// Distances are CIE76 ΔE*ab in CIELAB (sRGB, D65). A just noticeable difference is about 2.3; two
// patches that should read as different colours at a glance need far more: the bound is 25, which the
// old repairs amber (#f59f00, ΔE 10 from the brush's orange #f08c00) fails. Translucent patches are
// compared as they look on the plain surface: α·c + (1 − α)·surface (blended in sRGB, as the eye reads
// the screen; three blends in linear light, which moves these numbers by a few units, well inside 25).
import test from 'node:test';
import assert from 'node:assert/strict';
import { kPalette, kPatchOpacity, kIndexColors, kIndexColorsBeyond, layerLegend, cssHex } from '../../web/src/palette.js';
import { divergingColor, sequentialColor, cssColor, deviationHeatmap } from '../../web/src/views.js';

const kMinDeltaE = 25;
const hex = (c) => (typeof c === 'number' ? c : parseInt(c.replace('#', ''), 16));
const lin = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
function lab(c) {
  const h = hex(c);
  const r = lin(((h >> 16) & 255) / 255), g = lin(((h >> 8) & 255) / 255), b = lin((h & 255) / 255);
  const X = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047, Y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  const Z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
  const f = (t) => (t > 216 / 24389 ? Math.cbrt(t) : (24389 / 27 * t + 16) / 116);
  return [116 * f(Y) - 16, 500 * (f(X) - f(Y)), 200 * (f(Y) - f(Z))];
}
const deltaE = (a, b) => { const A = lab(a), B = lab(b); return Math.hypot(A[0] - B[0], A[1] - B[1], A[2] - B[2]); };
function over(c, alpha, under = kPalette.surface) {
  let out = 0;
  for (const k of [16, 8, 0]) out |= Math.round(alpha * ((hex(c) >> k) & 255) + (1 - alpha) * ((hex(under) >> k) & 255)) << k;
  return out;
}

// Every colour a constraint is drawn in, and the heatmaps' legends (sampled along both ramps, plus the
// grey of faces without a constraint).
const constraintColors = { direction: kPalette.direction, frameSecond: kPalette.frameSecond, selected: kPalette.selected,
  scaleUp: kPalette.scaleUp, scaleDown: kPalette.scaleDown, curve: kPalette.curve, preview: kPalette.preview, feature: kPalette.feature };
const heatColors = {};
for (let i = 0; i <= 20; i++) {
  heatColors[`diverging(${(i / 10 - 1).toFixed(1)})`] = hex(cssColor(divergingColor(i / 10 - 1)));
  heatColors[`sequential(${(i / 20).toFixed(2)})`] = hex(cssColor(sequentialColor(i / 20)));
}
const grey = deviationHeatmap('size-error', new Float32Array([NaN])).legend.stops.at(-1).color;
heatColors['no constraint grey'] = hex(grey);
const issues = { quadRepaired: kPalette.quadRepaired, quadProblem: kPalette.quadProblem, quadCurveGap: kPalette.quadCurveGap };

test('the constraint colours, the selection among them, differ from each other', () => {
  const names = Object.keys(constraintColors);
  for (let i = 0; i < names.length; i++) {
    for (let j = i + 1; j < names.length; j++) {
      const [a, b] = [constraintColors[names[i]], constraintColors[names[j]]];
      assert.ok(deltaE(a, b) >= kMinDeltaE, `${names[i]} ${cssHex(a)} vs ${names[j]} ${cssHex(b)}: ΔE ${deltaE(a, b).toFixed(1)}`);
    }
  }
  // The old selection orange fails it against the brush's orange.
  assert.ok(deltaE(0xff7f0e, kPalette.scaleUp) < kMinDeltaE);
});

test('the quad repairs / problems colours differ from every constraint colour and each other', () => {
  for (const [name, c] of Object.entries(issues)) {
    for (const [other, d] of Object.entries(constraintColors)) {
      assert.ok(deltaE(c, d) >= kMinDeltaE, `${name} ${cssHex(c)} vs ${other} ${cssHex(d)}: ΔE ${deltaE(c, d).toFixed(1)}`);
    }
  }
  const names = Object.keys(issues);
  for (let i = 0; i < names.length; i++)
    for (let j = i + 1; j < names.length; j++) assert.ok(deltaE(issues[names[i]], issues[names[j]]) >= kMinDeltaE, `${names[i]} vs ${names[j]}`);
});

test('…and from the heatmap legends and the singularity colours', () => {
  for (const [name, c] of Object.entries(issues)) {
    for (const [other, d] of Object.entries({ ...heatColors, ...Object.fromEntries(Object.entries(kIndexColors).map(([k, v]) => [`singularity ${k}`, v])) })) {
      assert.ok(deltaE(c, d) >= kMinDeltaE, `${name} ${cssHex(c)} vs ${other}: ΔE ${deltaE(c, d).toFixed(1)}`);
    }
  }
});

test('…also as the translucent patches look on the surface (repairs vs the scale regions)', () => {
  const patches = {
    quadRepaired: over(kPalette.quadRepaired, kPatchOpacity.quadRepaired),
    quadProblem: over(kPalette.quadProblem, kPatchOpacity.quadProblem),
  };
  const regions = {
    scaleUp: over(kPalette.scaleUp, kPatchOpacity.scale), scaleDown: over(kPalette.scaleDown, kPatchOpacity.scale),
    selected: over(kPalette.selected, kPatchOpacity.selected),
  };
  for (const [name, c] of Object.entries(patches)) {
    for (const [other, d] of Object.entries(regions)) {
      assert.ok(deltaE(c, d) >= kMinDeltaE, `${name} on the surface vs ${other} on the surface: ΔE ${deltaE(c, d).toFixed(1)}`);
    }
  }
  // The old amber fails this very check (so the bound means something).
  assert.ok(deltaE(over(0xf59f00, 0.45), regions.scaleUp) < kMinDeltaE);
});

test('singularity spheres differ from each other and from the patches they sit on', () => {
  const spheres = { ...Object.fromEntries(Object.entries(kIndexColors).map(([k, v]) => [`index ${k}`, v])),
    'index > 2': kIndexColorsBeyond.positive, 'index < -2': kIndexColorsBeyond.negative };
  const under = {
    surface: kPalette.surface, scaleUp: kPalette.scaleUp, scaleDown: kPalette.scaleDown,
    'scaleUp on the surface': over(kPalette.scaleUp, kPatchOpacity.scale), 'scaleDown on the surface': over(kPalette.scaleDown, kPatchOpacity.scale),
    'repair on the surface': over(kPalette.quadRepaired, kPatchOpacity.quadRepaired), quadSolid: kPalette.quadSolid,
  };
  const names = Object.keys(spheres);
  for (let i = 0; i < names.length; i++) {
    for (const [other, d] of Object.entries(under)) {
      const e = deltaE(spheres[names[i]], d);
      assert.ok(e >= kMinDeltaE, `${names[i]} ${spheres[names[i]]} vs ${other} ${cssHex(hex(d))}: ΔE ${e.toFixed(1)}`);
    }
    for (let j = i + 1; j < names.length; j++) {
      const e = deltaE(spheres[names[i]], spheres[names[j]]);
      assert.ok(e >= kMinDeltaE, `${names[i]} vs ${names[j]}: ΔE ${e.toFixed(1)}`);
    }
  }
  // The old +1/2 colour was the brush's orange itself.
  assert.equal(deltaE('#f08c00', kPalette.scaleUp), 0);
});

test('the layer legend lists each drawn colour once, only for visible layers', () => {
  const all = { constraints: true, glyphs: true, streamlines: false, ellipses: true, features: true, quads: true, quadOnly: false, quadIssues: true };
  const what = { kinds: new Set(['direction', 'frame', 'scaleUp', 'scaleDown', 'curve']), selected: true, field: true, symmetry: 4,
    ellipses: true, quads: true, features: true, repaired: true, problems: true, curveGaps: true };
  const rows = layerLegend(what, all);
  const colors = rows.map((r) => r.color);
  assert.equal(new Set(colors).size, colors.length, 'no colour twice');
  for (const c of [kPalette.direction, kPalette.frameSecond, kPalette.scaleUp, kPalette.scaleDown, kPalette.curve, kPalette.selected,
    kPalette.glyphU, kPalette.glyphV, kPalette.ellipse, kPalette.feature, kPalette.quadLine, kPalette.quadRepaired, kPalette.quadProblem, kPalette.quadCurveGap]) {
    assert.ok(colors.includes(cssHex(c)), `${cssHex(c)} is in the legend`);
  }
  // Hidden layers and absent things leave it.
  const some = layerLegend({ ...what, problems: false, curveGaps: false, kinds: new Set(['scaleUp']) }, { ...all, ellipses: false, glyphs: false });
  assert.deepEqual(some.map((r) => r.label), ['scale region, s ≥ 1', 'selected', 'feature curves', 'quad edges', 'quad repair patch']);
  // Quads only: the surface's layers are not drawn, so not listed.
  const quadOnly = layerLegend(what, { ...all, quadOnly: true });
  assert.deepEqual(quadOnly.map((r) => r.layer), ['features', 'quadOnly', 'quadIssues', 'quadIssues', 'quadIssues']);
  // A line field (N = 2) draws one glyph colour.
  assert.equal(layerLegend({ field: true, symmetry: 2 }, { glyphs: true }).length, 1);
});
