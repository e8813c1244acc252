// End to end: the documentation page examples/embed/index.html (built as /embed/) embeds three
// <metricframe-viewer>s — field (interactive), metric and quads (read-only) — each with its own worker.
// All solve; the interactive one takes a dragged direction and re-solves; a viewer given a non-http(s)
// mesh URL refuses it with a readable message. No console errors (a CSP violation would be one).
import { test, expect } from '@playwright/test';
import { collectErrors } from './helpers.js';

const viewerState = (page, id) => page.evaluate((i) => document.getElementById(i).state, id);

test('the embed page: three viewers on one page, interactive and read-only', async ({ page }) => {
  const errors = collectErrors(page);
  await page.goto('/embed/');
  await page.waitForFunction(() => [...document.querySelectorAll('metricframe-viewer')]
    .every((v) => v.state.status === 'solved' || v.state.error), null, { timeout: 120_000 });
  const field = await viewerState(page, 'viewer-field');
  const metric = await viewerState(page, 'viewer-metric');
  const quads = await viewerState(page, 'viewer-quads');
  for (const v of [field, metric, quads]) expect(v.error).toBeNull();
  expect(field).toMatchObject({ view: 'field', faces: 5856, index_sum: 2 });   // spot: χ = 2
  expect(metric).toMatchObject({ view: 'metric', faces: 500, index_sum: 0 });  // bob: χ = 0
  expect(quads.quads).toBeGreaterThan(0);
  // The design attribute: both bob viewers solved bob-scales.json's two regions.
  expect(metric.scales).toBe(2);
  expect(quads.scales).toBe(2);
  expect(field.scales).toBe(0);
  // Read-only viewers have no tools; the interactive one has.
  await expect(page.locator('#viewer-metric button')).toHaveCount(0);
  await expect(page.locator('#viewer-field button')).toHaveCount(3);

  // Interactive: Direction, drag across the middle of the cow, the field re-solves with it.
  await page.locator('#viewer-field button', { hasText: 'Direction' }).click();
  const box = await page.locator('#viewer-field').boundingBox();
  const x = box.x + box.width / 2, y = box.y + box.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 6; i++) await page.mouse.move(x + 8 * i, y - 2 * i);
  await page.mouse.up();
  await page.waitForFunction(() => { const s = document.getElementById('viewer-field').state; return s.directions === 1 && s.status === 'solved'; });
  expect((await viewerState(page, 'viewer-field')).index_sum).toBe(2);
  await page.waitForTimeout(200);
  await page.screenshot({ path: 'tests/e2e/screenshots/embed.png', fullPage: true });

  // Attributes are validated: javascript: is never fetched.
  const refused = await page.evaluate(() => new Promise((resolve) => {
    const v = document.createElement('metricframe-viewer');
    v.setAttribute('mesh', 'javascript:alert(1)');
    v.addEventListener('metricframe-error', (e) => resolve(e.detail));
    document.body.append(v);
  }));
  expect(refused).toMatch(/mesh: only http\(s\) URLs are fetched/);
  expect(errors).toEqual([]);
});
