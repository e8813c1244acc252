// End to end: work is never lost. A drawn constraint is saved as a design file (download checked), the
// session is autosaved in browser storage and offered back after a reload, and restored exactly; a bad
// design file gives a readable message and leaves the design as it was; the help overlay opens with ?
// and closes with Escape; a mesh URL parameter that is not http(s) is refused by name.
import fs from 'node:fs';
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, visibleFaceNearCentre, drag } from './helpers.js';

test('save design, autosave → reload → restore, bad design file, help overlay', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=bob_small');
  await page.click('#tool-direction');
  const t = await visibleFaceNearCentre(page);
  expect(t).not.toBeNull();
  await drag(page, t.x, t.y, 40, 20);
  let s = await state(page);
  expect(s.constraints).toHaveLength(1);
  expect(s.autosaves).toBeGreaterThan(0);
  const drawn = s.constraints[0];

  // Save design: a design file v1 with exactly that direction.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-design')]);
  expect(download.suggestedFilename()).toBe('bob_small-design.json');
  const saved = JSON.parse(fs.readFileSync(await download.path(), 'utf8'));
  expect(saved).toMatchObject({ format: 'metricframe-design', version: 1 });
  expect(saved.directions).toEqual([{ face: drawn.face, direction: drawn.direction }]);

  // Reload: the autosaved session is offered back (and not yet applied), then restored exactly.
  await page.reload();
  await page.waitForFunction(() => window.__metricframe?.state.loads > 0 && window.__metricframe.state.busy === null);
  s = await state(page);
  expect(s.restoreOffered).toBe(true);
  expect(s.constraints).toEqual([]);
  await expect(page.locator('#restore-banner')).toBeVisible();
  await expect(page.locator('#restore-text')).toContainText('bob_small.obj with 1 constraint');
  await page.click('#restore-yes');
  await page.waitForFunction(() => window.__metricframe.state.constraints.length === 1 && window.__metricframe.state.busy === null);
  s = await state(page);
  expect(s.restoreOffered).toBe(false);
  expect(s.mesh.name).toBe('bob_small.obj');
  expect(s.constraints[0].face).toBe(drawn.face);
  expect(s.constraints[0].direction).toEqual(drawn.direction);   // JSON round trip of doubles is exact
  await expect(page.locator('#restore-banner')).toBeHidden();

  // Bad design files: not JSON, and a face id out of range — readable, named, design unchanged.
  await page.setInputFiles('#design-input', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"format": ') });
  await page.waitForFunction(() => window.__metricframe.state.error !== null);
  s = await state(page);
  expect(s.error).toMatch(/broken\.json: not valid JSON/);
  expect(s.constraints).toHaveLength(1);
  const far = { format: 'metricframe-design', version: 1, directions: [{ face: 10 ** 6, direction: [1, 0, 0] }] };
  await page.setInputFiles('#design-input', { name: 'far.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(far)) });
  await page.waitForFunction(() => /far\.json/.test(window.__metricframe.state.error || ''));
  s = await state(page);
  expect(s.error).toMatch(/directions\[0\]\.face: must be a face id in \[0, 500\)/);
  expect(s.error).toMatch(/current design is unchanged/);
  expect(s.constraints[0].face).toBe(drawn.face);

  // Auto re-solve: turning it on solves; the next edit re-solves by itself (warm start), the result
  // answers the current design (not stale) and holds both directions.
  const solves = s.solves;
  await page.check('#auto-solve');
  await page.waitForFunction((n) => window.__metricframe.state.solves > n && !window.__metricframe.state.busy, solves);
  await page.click('#tool-direction');
  const t2 = await page.evaluate(([x, y]) => window.__metricframe.faceAt(x, y), [t.x - 40, t.y + 10]);
  expect(t2).not.toBeNull();
  await drag(page, t.x - 40, t.y + 10, 30, -30);
  await page.waitForFunction((n) => { const st = window.__metricframe.state; return st.solves > n + 1 && !st.busy && st.result && !st.result.stale; }, solves);
  s = await state(page);
  expect(s.error).toBeNull();
  expect(s.result.alignment).toHaveLength(2);
  await page.uncheck('#auto-solve');

  // Help overlay.
  await page.locator('body').press('?');
  await expect(page.locator('#help')).toBeVisible();
  await expect(page.locator('#help')).toContainText('Ctrl+Z');
  await page.keyboard.press('Escape');
  await expect(page.locator('#help')).toBeHidden();
  await page.screenshot({ path: 'tests/e2e/screenshots/persistence.png' });

  // A mesh URL parameter that is not http(s) is refused, naming the parameter.
  await page.goto('/?mesh=javascript:alert(1)');
  await page.waitForFunction(() => window.__metricframe?.state.error);
  s = await state(page);
  expect(s.error).toMatch(/mesh URL parameter: only http\(s\) URLs are fetched/);
  expect(s.mesh).toBeNull();
  expect(errors).toEqual([]);
});
