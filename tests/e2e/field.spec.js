// End to end: an example mesh, one direction drawn with the mouse, Solve in the wasm worker, then the
// field's properties read from the page's test state.
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, visibleFaceNearCentre, drag, solveAndWait } from './helpers.js';

// χ = 2 − 2g for these closed meshes (examples/README.md): Poincaré–Hopf makes the singularity indices
// of any field sum to it, exactly (indices are integers / N, so the check is exact up to printing).
const kCases = [
  { mesh: 'spot', faces: 5856, chi: 2, screenshot: 'field.png' },
  { mesh: 'bob_small', faces: 500, chi: 0, screenshot: 'field-bob.png' },
];

for (const c of kCases) {
  test(`${c.mesh}: a dragged direction constrains the cross field; indices sum to χ = ${c.chi}`, async ({ page }) => {
    const errors = collectErrors(page);
    const s0 = await openApp(page, `?mesh=${c.mesh}`);
    expect(s0.mesh.faces).toBe(c.faces);
    expect(s0.constraints).toEqual([]);

    await page.click('#tool-direction');
    const target = await visibleFaceNearCentre(page);
    expect(target, 'some face is visible').not.toBeNull();
    await drag(page, target.x, target.y, 60, -25);

    const s1 = await state(page);
    expect(s1.constraints).toHaveLength(1);
    expect(s1.constraints[0].face).toBe(target.face);
    const d = s1.constraints[0].direction;
    expect(Math.hypot(...d)).toBeCloseTo(1, 6);

    const s2 = await solveAndWait(page);
    const r = s2.result;
    expect(r.symmetry).toBe(4);
    // The constraint is enforced by a soft alignment term with a large weight (w_a = 1e3, Sec. 4.3);
    // the brief's tolerance is 1°.
    expect(r.alignment).toHaveLength(1);
    expect(r.alignment[0].face).toBe(target.face);
    expect(r.alignment[0].angle_deg).not.toBeNull();
    expect(r.alignment[0].angle_deg).toBeLessThan(1);
    expect(r.index_sum).toBeCloseTo(c.chi, 9);
    // The singularity list agrees with the report: Σ k / N = χ.
    const sum = Object.entries(r.singularities_by_index).reduce((t, [k, n]) => t + Number(k) * n, 0);
    expect(sum / r.symmetry).toBeCloseTo(c.chi, 9);
    if (c.chi !== 0) expect(r.singularity_count).toBeGreaterThan(0);
    expect(r.stale).toBe(false);

    await expect(page.locator('#result-stats')).toContainText('index sum');
    await page.waitForTimeout(200);   // the on-demand render of the field lands in the next frame
    await page.screenshot({ path: `tests/e2e/screenshots/${c.screenshot}` });
    expect(errors).toEqual([]);
  });
}

test('constraint edits: select, delete, undo and redo', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=spot');
  await page.click('#tool-direction');
  const target = await visibleFaceNearCentre(page);
  await drag(page, target.x, target.y, 50, 0);
  await drag(page, target.x, target.y, 0, 50);     // the same face again: replaces, not adds
  let s = await state(page);
  expect(s.constraints).toHaveLength(1);
  const id = s.constraints[0].id;
  await expect(page.locator('#constraint-list li')).toHaveCount(1);

  await page.keyboard.press('Control+z');         // back to the first direction
  s = await state(page);
  expect(s.constraints).toHaveLength(1);
  expect(s.constraints[0].id).not.toBe(id);
  await page.keyboard.press('Control+z');         // back to none
  expect((await state(page)).constraints).toHaveLength(0);
  await page.keyboard.press('Control+Shift+z');
  await page.keyboard.press('Control+Shift+z');
  s = await state(page);
  expect(s.constraints.map((x) => x.id)).toEqual([id]);
  expect(s.canRedo).toBe(false);

  await page.locator('#constraint-list li').first().click();   // select from the list
  expect((await state(page)).selected).toBe(id);
  await page.keyboard.press('Delete');
  expect((await state(page)).constraints).toHaveLength(0);
  await page.click('#undo');
  expect((await state(page)).constraints).toHaveLength(1);
  // A click (no drag) on the constrained face selects its constraint.
  await page.click('#clear-constraints');
  await page.click('#undo');
  await page.mouse.click(target.x, target.y);
  expect((await state(page)).selected).toBe(id);
  await page.click('#delete-constraint');
  expect((await state(page)).constraints).toHaveLength(0);
  expect(errors).toEqual([]);
});

test('Cancel stops a running solve (at once, and mid-stage with Escape); the next solve still works', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=spot');
  // Solve, then Cancel in the same task: the cancel lands while the worker is busy, deterministically.
  await page.evaluate(() => { document.getElementById('solve').click(); document.getElementById('cancel').click(); });
  await page.waitForFunction(() => window.__metricframe.state.busy === null);
  let s = await state(page);
  expect(s.error).toBeNull();
  expect(s.message).toBe('Solve cancelled.');
  expect(s.solves).toBe(0);
  expect(s.result).toBeNull();
  await expect(page.locator('#progress')).toBeHidden();
  // The client replaced its worker and reloaded spot into it: solving works and is spot's field.
  s = await solveAndWait(page);
  expect(s.result.index_sum).toBeCloseTo(2, 9);
  const first = s.result;

  // Mid-solve: with quads (a longer solve), the progress bar shows the stage the worker reports; Escape
  // cancels once a stage past the start is running. The previous result stays, and so does the design.
  await page.check('#solve-quads');
  await page.click('#solve');
  await page.waitForFunction(() => { const p = window.__metricframe.state.progress; return p && p.stage !== 'start'; }, null, { polling: 50 });
  s = await state(page);
  expect(s.busy).toBe('solving');
  await expect(page.locator('#progress')).toBeVisible();
  // The bar's text and the stage reported, read in one task (the stage moves on meanwhile).
  const shown = await page.evaluate(() => ({ text: document.getElementById('progress-text').textContent, p: window.__metricframe.state.progress }));
  expect(shown.text.startsWith(shown.p.stage), `the bar names the stage: ${shown.text}`).toBe(true);
  await expect(page.locator('#cancel')).toBeEnabled();
  console.log(`[field] cancelled at stage ${s.progress.stage} (${(100 * s.progress.fraction).toFixed(0)} %: ${s.progress.message})`);
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => window.__metricframe.state.busy === null);
  s = await state(page);
  expect(s.message).toBe('Solve cancelled.');
  expect(s.error).toBeNull();
  expect(s.solves).toBe(1);
  expect(s.result.quad_count).toBeNull();                 // the result shown is still the first one
  expect(s.result.index_sum).toBe(first.index_sum);
  await expect(page.locator('#progress')).toBeHidden();
  await expect(page.locator('#cancel')).toBeDisabled();
  expect(errors).toEqual([]);
});
