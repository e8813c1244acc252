// End to end: every design tool draws its primitive on spot (direction with a length, full frame, scale
// brush, sketched curve), the constraints are listed, selectable, editable and deletable with undo, the
// parameters panel and the automatic toggles write the design file v1, and the wasm parser (the judge of
// schema/design.schema.json) accepts the result: the solve succeeds with the metric stage. Then the
// feature detection's dihedral slider on the cube.
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, visibleFaceNearCentre, drag, solveAndWait } from './helpers.js';

// A visible face at a screen offset from p (and its position), or null.
async function faceNear(page, p, dx, dy) {
  const face = await page.evaluate(([x, y]) => window.__metricframe.faceAt(x, y), [p.x + dx, p.y + dy]);
  return face === null ? null : { face, x: p.x + dx, y: p.y + dy };
}

test('tools: direction+length, frame, scale brush, curve; edit, delete, undo; parameters; solve', async ({ page }) => {
  const errors = collectErrors(page);
  const s0 = await openApp(page, '?mesh=spot');
  const h = s0.mesh.mean_edge;
  const c = await visibleFaceNearCentre(page);
  expect(c, 'a face near the centre is visible').not.toBeNull();

  // Direction with a length (keyboard shortcut D selects the tool).
  await page.keyboard.press('d');
  await page.fill('#opt-length', String(4 * h));
  await drag(page, c.x, c.y, 50, -10);
  let s = await state(page);
  expect(s.tool).toBe('direction');
  expect(s.constraints).toHaveLength(1);
  expect(s.constraints[0]).toMatchObject({ kind: 'direction', face: c.face, length: 4 * h });

  // A full frame on another face: d2 at 60° from d1, lengths l1 ≠ l2 (skew and anisotropy).
  await page.click('#tool-frame');
  await page.fill('#opt-l1', String(2 * h));
  await page.fill('#opt-l2', String(5 * h));
  await page.fill('#opt-angle', '60');
  const f = await faceNear(page, c, -70, 20);
  expect(f).not.toBeNull();
  await drag(page, f.x, f.y, 40, 0);
  s = await state(page);
  const frame = s.constraints.find((x) => x.kind === 'frame');
  expect(frame).toMatchObject({ face: f.face, l1: 2 * h, l2: 5 * h });
  // d1 and d2 are unit vectors in the face plane at 60° (the design stores world vectors).
  const dot = frame.d1.reduce((t, x, i) => t + x * frame.d2[i], 0);
  expect(dot).toBeCloseTo(Math.cos(Math.PI / 3), 5);

  // The scale brush paints a region of faces with s = 2.
  await page.click('#tool-brush');
  await page.fill('#opt-radius', '5');
  await page.dispatchEvent('#opt-radius', 'change');
  await page.fill('#opt-scale', '2');
  const b = await faceNear(page, c, 60, 50);
  expect(b).not.toBeNull();
  await drag(page, b.x, b.y, 20, 10);
  s = await state(page);
  const scale = s.constraints.find((x) => x.kind === 'scale');
  expect(scale.s).toBe(2);
  expect(scale.faces.length).toBeGreaterThan(3);
  expect(scale.faces).not.toContain(frame.face);          // a frame's face keeps only its frame (rule 9)

  // A curve sketched across the body: points are surface points with barycentric weights summing to 1.
  await page.click('#tool-curve');
  const k = await faceNear(page, c, -60, -40);
  expect(k).not.toBeNull();
  await drag(page, k.x, k.y, 120, 0);
  s = await state(page);
  const curve = s.constraints.find((x) => x.kind === 'curve');
  expect(curve.points.length).toBeGreaterThanOrEqual(2);
  for (const p of curve.points) {
    expect(p.bary.reduce((t, x) => t + x, 0)).toBeCloseTo(1, 9);
    for (const w of p.bary) expect(w).toBeGreaterThanOrEqual(-1e-6);
  }
  await expect(page.locator('#constraint-list li')).toHaveCount(4);

  // The design file v1 holds all four.
  expect(s.design).toMatchObject({ format: 'metricframe-design', version: 1 });
  expect(s.design.directions).toHaveLength(1);
  expect(s.design.frames).toHaveLength(1);
  expect(s.design.scales).toHaveLength(1);
  expect(s.design.curves).toHaveLength(1);

  // Every constraint is visible: one drawable per item, of its kind, in its palette colour; the
  // "Colours" legend names each kind drawn (palette.js), and the selected one (the curve, just drawn).
  const drawables = () => page.evaluate(() => window.__metricframe.constraintDrawables());
  const palette = { direction: 0xc2187a, frameSecond: 0x6741d9, selected: 0xf783ac, scaleUp: 0xf08c00, curve: 0x2b8a3e };
  let drawn = await drawables();
  expect(drawn.map((d) => d.kind).sort()).toEqual(['curve', 'direction', 'frame', 'scale']);
  const colorsOf = (kind) => drawn.find((d) => d.kind === kind).colors.sort();
  expect(drawn.find((d) => d.selected).kind).toBe('curve');
  expect(colorsOf('curve')).toEqual([palette.selected]);
  expect(colorsOf('direction')).toEqual([palette.direction]);
  expect(colorsOf('frame')).toEqual([palette.direction, palette.frameSecond].sort());
  expect(colorsOf('scale')).toEqual([palette.scaleUp]);
  const legendLabels = await page.locator('#layer-legend-items li').allInnerTexts();
  for (const l of ['direction / frame d₁', 'frame d₂', 'scale region, s ≥ 1', 'curve', 'selected']) expect(legendLabels).toContain(l);

  // Each kind is selectable by a click on its face (orbit tool) and editable through its numbers;
  // each edit is one undoable step. Direction: its length, then none (direction only).
  await page.keyboard.press('o');
  await page.mouse.click(c.x, c.y);
  expect((await state(page)).selected).toBe(s.constraints.find((x) => x.kind === 'direction').id);
  drawn = await drawables();
  expect(drawn.find((d) => d.kind === 'direction').colors).toEqual([palette.selected]);   // shown selected
  await page.fill('#edit-length', String(6 * h));
  await page.dispatchEvent('#edit-length', 'change');
  expect((await state(page)).constraints.find((x) => x.kind === 'direction').length).toBe(6 * h);
  await page.fill('#edit-length', '');
  await page.dispatchEvent('#edit-length', 'change');
  expect((await state(page)).constraints.find((x) => x.kind === 'direction').length).toBeUndefined();
  // Frame: l₁, l₂ and the angle d₁→d₂ (d₂ turns in the face plane; d₁ stays).
  await page.mouse.click(f.x, f.y);
  expect((await state(page)).selected).toBe(frame.id);
  await expect(page.locator('#edit-angle')).toHaveValue('60');
  await page.fill('#edit-l1', String(3 * h));
  await page.dispatchEvent('#edit-l1', 'change');
  await page.fill('#edit-angle', '100');
  await page.dispatchEvent('#edit-angle', 'change');
  let fr = (await state(page)).constraints.find((x) => x.kind === 'frame');
  expect(fr.l1).toBe(3 * h);
  expect(fr.d1).toEqual(frame.d1);
  expect(fr.d1.reduce((t, x, i) => t + x * fr.d2[i], 0)).toBeCloseTo(Math.cos(100 * Math.PI / 180), 5);
  expect(Math.hypot(...fr.d2)).toBeCloseTo(1, 9);
  await page.fill('#edit-angle', '200');                  // refused, with its range
  await page.dispatchEvent('#edit-angle', 'change');
  expect((await state(page)).error).toMatch(/Angle d₁→d₂ \(°\) must be a number in \[5, 175\]/);
  await page.click('#undo');
  await page.click('#undo');
  fr = (await state(page)).constraints.find((x) => x.kind === 'frame');
  expect(fr).toMatchObject({ l1: 2 * h, d2: frame.d2 });
  // Curve: its rate, a number instead of κ.
  await page.locator('#constraint-list li[data-kind="curve"]').click();
  await page.fill('#edit-rate', '0.25');
  await page.dispatchEvent('#edit-rate', 'change');
  expect((await state(page)).constraints.find((x) => x.kind === 'curve').rate).toBe(0.25);
  expect((await state(page)).design.curves[0].rate).toBe(0.25);
  // Scale region: a click on one of its faces selects it.
  await page.mouse.click(b.x, b.y);
  expect((await state(page)).selected).toBe(scale.id);
  // Each kind deletes (Delete key, or the button) and comes back with undo.
  for (const kind of ['direction', 'frame', 'scale']) {
    await page.locator(`#constraint-list li[data-kind="${kind}"]`).click();
    if (kind === 'frame') await page.click('#delete-constraint'); else await page.keyboard.press('Delete');
    expect((await state(page)).constraints.some((x) => x.kind === kind), `${kind} deleted`).toBe(false);
    expect((await drawables()).some((d) => d.kind === kind), `${kind} no longer drawn`).toBe(false);
    await page.keyboard.press('Control+z');
    expect((await state(page)).constraints.some((x) => x.kind === kind), `${kind} back`).toBe(true);
  }

  // Select the scale region from the list and edit its size; select the curve and delete it; undo.
  await page.locator('#constraint-list li[data-kind="scale"]').click();
  await page.fill('#edit-s', '0.5');
  await page.dispatchEvent('#edit-s', 'change');
  expect((await state(page)).constraints.find((x) => x.kind === 'scale').s).toBe(0.5);
  await page.locator('#constraint-list li[data-kind="curve"]').click();
  expect((await state(page)).selected).toBe(curve.id);
  await page.keyboard.press('Delete');
  expect((await state(page)).constraints.some((x) => x.kind === 'curve')).toBe(false);
  await page.keyboard.press('Control+z');
  expect((await state(page)).constraints.some((x) => x.kind === 'curve')).toBe(true);

  // Parameters: paper defaults shown; an edit is undoable; out of range is refused with its range.
  expect(s.params).toMatchObject({ lambda_star: 0.95, omega_c: 0, w_s: 0.01, w_d: 0.01, w_c: 0.01, w_perp: 0, w_a: 1000, symmetry: 4, target_quads: null });
  for (const [id, v] of [['#p-lambda_star', '0.95'], ['#p-omega_c', '0'], ['#p-w_s', '0.01'], ['#p-w_d', '0.01'], ['#p-w_c', '0.01'], ['#p-w_perp', '0'], ['#p-w_a', '1000'], ['#p-target_quads', '']]) {
    await expect(page.locator(id)).toHaveValue(v);
  }
  await expect(page.locator('#symmetry')).toHaveValue('4');
  await page.fill('#p-lambda_star', '0.8');
  await page.dispatchEvent('#p-lambda_star', 'change');
  expect((await state(page)).design.parameters.lambda_star).toBe(0.8);
  await page.fill('#p-w_s', '-1');
  await page.dispatchEvent('#p-w_s', 'change');
  s = await state(page);
  expect(s.error).toMatch(/w_s must be a number in \[0, Infinity\]/);
  expect(s.params.w_s).toBe(0.01);
  await page.click('#undo');                      // (Ctrl+Z inside a number field is the field's own undo)
  expect((await state(page)).params.lambda_star).toBe(0.95);
  // Every other parameter, then "Paper defaults" puts them all back in one step.
  for (const [key, v] of [['omega_c', '50'], ['w_s', '0.1'], ['w_d', '0.2'], ['w_c', '0.3'], ['w_perp', '0.01'], ['w_a', '10'], ['target_quads', '300']]) {
    await page.fill(`#p-${key}`, v);
    await page.dispatchEvent(`#p-${key}`, 'change');
    expect((await state(page)).design.parameters[key], key).toBe(Number(v));
  }
  await page.selectOption('#symmetry', '6');
  expect((await state(page)).design.parameters.symmetry).toBe(6);
  await page.click('#reset-params');
  s = await state(page);
  expect(s.params).toMatchObject({ lambda_star: 0.95, omega_c: 0, w_s: 0.01, w_d: 0.01, w_c: 0.01, w_perp: 0, w_a: 1000, symmetry: 4, target_quads: null });
  await page.click('#undo');
  expect((await state(page)).params).toMatchObject({ w_a: 10, symmetry: 6, target_quads: 300 });
  await page.click('#reset-params');
  // The automatic constraints' toggles write the design's auto block.
  for (const [id, key] of [['#auto-curvature', 'curvature'], ['#auto-boundary', 'boundary'], ['#auto-features', 'features']]) {
    await page.check(id);
    expect((await state(page)).design.auto[key], key).toBe(true);
    await page.uncheck(id);
    expect((await state(page)).design.auto[key] ?? false, key).toBe(false);
  }
  await page.check('#auto-sizing');
  await page.fill('#auto-smax', String(h));
  await page.dispatchEvent('#auto-smax', 'change');
  await page.fill('#auto-smin', String(2 * h));
  await page.dispatchEvent('#auto-smin', 'change');
  s = await state(page);
  expect(s.error).toMatch(/s_min must not exceed s_max/);
  expect(s.autos).toMatchObject({ feature_sizing: true, s_max: h, s_min: null });
  await page.uncheck('#auto-sizing');

  // The solver accepts the design (its parser would name any invalid field) and runs the metric stage.
  s = await solveAndWait(page);
  expect(s.result.report.metric, 'the metric stage ran').toBeTruthy();
  expect(s.result.index_sum).toBeCloseTo(2, 9);
  await page.waitForTimeout(200);
  await page.screenshot({ path: 'tests/e2e/screenshots/design-tools.png' });

  // Per-face angle error of the metric against the frame's angle (60°): the frame's face, and only it,
  // has an angle constraint; the value is finite, non-negative, in degrees.
  await page.selectOption('#surface-mode', 'angle-error');
  s = await state(page);
  expect(s.heatStats.constrained_faces).toBe(1);
  expect(s.heatStats.max).toBeGreaterThanOrEqual(0);
  expect(s.heatStats.max).toBeGreaterThanOrEqual(s.result.report.metric.angle_deviation_deg * (1 - 1e-5));
  await expect(page.locator('#heat-legend-title')).toHaveText(/Angle error/);
  await page.waitForTimeout(200);
  await page.screenshot({ path: 'tests/e2e/screenshots/views-angle-error.png' });
  await page.selectOption('#surface-mode', 'plain');

  // Feature curves of the cube: 12 sharp edges (90° dihedral) → detected at 45°, none at 90° (the
  // threshold is strict: deviation from flat must exceed it).
  await page.click('#gallery button[data-mesh="cube"]');
  await page.waitForFunction(() => window.__metricframe.state.mesh?.name === 'cube.obj' && !window.__metricframe.state.busy);
  expect((await state(page)).constraints).toEqual([]);
  await page.check('#show-features');
  await page.waitForFunction(() => window.__metricframe.state.features !== null);
  s = await state(page);
  expect(s.features.angle).toBe(45);
  expect(s.features.edges).toBeGreaterThanOrEqual(12);
  await page.locator('#feature-angle').fill('90');
  await page.waitForFunction(() => window.__metricframe.state.features?.angle === 90);
  s = await state(page);
  expect(s.features.edges).toBe(0);
  expect(s.design.parameters.feature_angle_deg).toBe(90);
  await page.locator('#feature-angle').fill('30');
  await page.check('#auto-features');
  await page.waitForFunction(() => window.__metricframe.state.features?.angle === 30);
  s = await state(page);
  expect(s.design.auto.features).toBe(true);
  await page.waitForTimeout(150);
  await page.screenshot({ path: 'tests/e2e/screenshots/features.png' });
  expect(errors).toEqual([]);
});
