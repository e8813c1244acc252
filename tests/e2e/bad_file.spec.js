// Bad input in the browser: a garbage mesh file, chosen or dropped, shows the loader's message and the
// mesh loaded before stays — drawn, in the readout, and in the solver.
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, solveAndWait } from './helpers.js';

const kGarbage = 'this is not a mesh\nv 1 2\nf 1 2 99\n\u0000\u0001binary junk\n';

async function expectStillSpot(page) {
  const s = await state(page);
  expect(s.busy).toBeNull();
  expect(s.error).toContain('garbage.obj');
  expect(s.error.length).toBeGreaterThan('Could not load garbage.obj: '.length);
  expect(s.mesh.name).toBe('spot.obj');
  expect(s.mesh.faces).toBe(5856);
  await expect(page.locator('#status')).toHaveClass(/error/);
  await expect(page.locator('#status')).toContainText('garbage.obj');
  await expect(page.locator('#mesh-name')).toHaveText('spot.obj');
}

async function waitForLoadError(page) {
  await page.waitForFunction(() => {
    const s = window.__metricframe.state;
    return s.busy === null && s.error !== null;
  });
}

test('choosing a garbage .obj shows a readable error and keeps the previous mesh', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=spot');
  await page.setInputFiles('#file-input', { name: 'garbage.obj', mimeType: 'text/plain', buffer: Buffer.from(kGarbage) });
  await waitForLoadError(page);
  await expectStillSpot(page);
  await page.screenshot({ path: 'tests/e2e/screenshots/bad-file.png' });
  // The solver still has spot: a solve goes through and reports spot's χ.
  const s = await solveAndWait(page);
  expect(s.result.index_sum).toBeCloseTo(2, 9);
  if (s.result.report.mesh && s.result.report.mesh.faces !== undefined) expect(s.result.report.mesh.faces).toBe(5856);
  expect(errors).toEqual([]);
});

test('dropping a garbage .obj on the view shows a readable error and keeps the previous mesh', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=spot');
  const dataTransfer = await page.evaluateHandle((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'garbage.obj', { type: 'text/plain' }));
    return dt;
  }, kGarbage);
  await page.dispatchEvent('#viewport', 'dragenter', { dataTransfer });
  await expect(page.locator('#drop-overlay')).toBeVisible();
  await page.dispatchEvent('#viewport', 'drop', { dataTransfer });
  await waitForLoadError(page);
  await expect(page.locator('#drop-overlay')).toBeHidden();
  await expectStillSpot(page);
  expect(errors).toEqual([]);
});

test('the app opens on spot; the URL and the gallery pick meshes', async ({ page }) => {
  const errors = collectErrors(page);
  let s = await openApp(page, '');
  expect(s.mesh.name).toBe('spot.obj');
  await expect(page.locator('#mesh-stats')).toContainText('5856');
  s = await openApp(page, '?mesh=cube');
  expect(s.mesh.name).toBe('cube.obj');
  expect(s.mesh.faces).toBe(48);
  await page.click('#gallery button[data-mesh="bob_small"]');
  await page.waitForFunction(() => window.__metricframe.state.loads >= 2 && window.__metricframe.state.busy === null);
  s = await state(page);
  expect(s.mesh.name).toBe('bob_small.obj');
  expect(s.mesh.faces).toBe(500);
  expect(s.error).toBeNull();
  expect(errors).toEqual([]);
});
