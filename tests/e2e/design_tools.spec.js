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
  expect(s.params).toMatchObject({ lambda_star: 0.95, omega_c: 0, w_s: 0.01, w_d: 0.01, w_c: 0.01, symmetry: 4 });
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
