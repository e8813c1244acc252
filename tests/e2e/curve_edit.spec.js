// End to end: editing a sketched curve on spot like a user — select it, drag one of its point handles
// to another place on the surface (the point is snapped: it lands on the face under the pointer, with
// barycentric weights of that face), delete a point, delete the curve; every edit undone with Ctrl+Z and
// redone with Ctrl+Shift+Z.
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, visibleFaceNearCentre, drag } from './helpers.js';

const handles = (page) => page.evaluate(() => window.__metricframe.curveHandles());
const faceAt = (page, x, y) => page.evaluate(([a, b]) => window.__metricframe.faceAt(a, b), [x, y]);
const curveOf = (s) => s.constraints.find((c) => c.kind === 'curve');

test('curve editing: drag a point on the surface, delete a point, delete the curve; undo/redo', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=spot');
  const c = await visibleFaceNearCentre(page);
  expect(c, 'a face near the centre is visible').not.toBeNull();

  // Sketch a curve across the body; the curve is selected after drawing and shows its handles.
  await page.keyboard.press('c');
  await drag(page, c.x - 60, c.y, 120, 0);
  let s = await state(page);
  const drawn = curveOf(s);
  expect(drawn.points.length).toBeGreaterThanOrEqual(4);
  expect(s.selected).toBe(drawn.id);
  let h = await handles(page);
  expect(h).toHaveLength(drawn.points.length);

  // Drag the second point 35 px down (in orbit mode: handles come before orbiting).
  await page.keyboard.press('o');
  const k = 1;
  const target = { x: h[k].x, y: h[k].y + 35 };
  const targetFace = await faceAt(page, target.x, target.y);
  expect(targetFace, 'the drop point is on the surface').not.toBeNull();
  await drag(page, h[k].x, h[k].y, 0, 35);
  s = await state(page);
  const moved = curveOf(s);
  expect(moved.points).toHaveLength(drawn.points.length);
  expect(moved.points[k].face).toBe(targetFace);               // snapped to the face under the pointer
  expect(moved.points[k].bary.reduce((t, x) => t + x, 0)).toBeCloseTo(1, 9);
  for (const w of moved.points[k].bary) expect(w).toBeGreaterThanOrEqual(-1e-6);
  moved.points.forEach((p, i) => { if (i !== k) expect(p).toEqual(drawn.points[i]); });   // the others stay
  // Its handle followed it to the drop point (the handle is the lifted surface point: within a few px).
  h = await handles(page);
  expect(Math.hypot(h[k].x - target.x, h[k].y - target.y)).toBeLessThan(6);
  expect(s.design.curves[0].points[k].face).toBe(targetFace);

  await page.keyboard.press('Control+z');
  expect(curveOf(await state(page)).points).toEqual(drawn.points);
  await page.keyboard.press('Control+Shift+z');
  expect(curveOf(await state(page)).points).toEqual(moved.points);

  // Click the last point's handle to select it, then Delete removes that point only.
  h = await handles(page);
  const last = h.length - 1;
  await page.mouse.click(h[last].x, h[last].y);
  s = await state(page);
  expect(s.selectedPoint).toEqual({ id: drawn.id, index: last });
  await expect(page.locator('#delete-point')).toBeEnabled();
  await page.keyboard.press('Delete');
  s = await state(page);
  expect(curveOf(s).points).toEqual(moved.points.slice(0, last));
  expect(s.selectedPoint).toBeNull();
  await page.keyboard.press('Control+z');
  expect(curveOf(await state(page)).points).toEqual(moved.points);
  await page.keyboard.press('Control+Shift+z');
  expect(curveOf(await state(page)).points).toHaveLength(last);
  await page.waitForTimeout(150);
  await page.screenshot({ path: 'tests/e2e/screenshots/curve-edit.png' });

  // The whole curve: select it in the list (no point selected), Delete; undo brings it back.
  await page.locator('#constraint-list li[data-kind="curve"]').click();
  if ((await state(page)).selected !== drawn.id) await page.locator('#constraint-list li[data-kind="curve"]').click();
  expect((await state(page)).selectedPoint).toBeNull();
  await page.keyboard.press('Delete');
  expect(curveOf(await state(page))).toBeUndefined();
  await page.keyboard.press('Control+z');
  expect(curveOf(await state(page)).points).toHaveLength(last);
  await page.keyboard.press('Control+Shift+z');
  expect(curveOf(await state(page))).toBeUndefined();
  expect(errors).toEqual([]);
});
