// Browser faults and the app's network / CSP rules (issue 8): a crashed solver worker is replaced,
// the page says what happened, the design survives and the next solve works; the app requests
// nothing but its own assets; both pages carry a Content-Security-Policy; the app is cross-origin
// isolated (the threaded solver), the embed page is not.
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, visibleFaceNearCentre, drag, solveAndWait } from './helpers.js';

test('a crashed solver worker is replaced; the page says so; the design and the next solve survive', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=spot');
  await page.click('#tool-direction');
  const target = await visibleFaceNearCentre(page);
  expect(target).not.toBeNull();
  await drag(page, target.x, target.y, 60, -25);
  const before = await state(page);
  expect(before.constraints).toHaveLength(1);

  // An uncaught exception in the worker's global scope: the Worker's 'error' event, as a wasm
  // abort or a bug in the worker would raise it.
  // The solver's worker, not the threaded module's pthread workers it started (they are the page's too).
  const workers = page.workers().filter((w) => !w.url().includes('metricframe_wasm_threads'));
  expect(workers.length).toBe(1);
  await Promise.all(workers.map((w) => w.evaluate(() => { setTimeout(() => { throw new Error('simulated worker crash'); }, 0); })));
  await page.waitForFunction(() => (window.__metricframe.state.error || '').includes('restarted'));
  const after = await state(page);
  expect(after.error).toContain('simulated worker crash');
  expect(after.error).toContain('design is intact');
  await expect(page.locator('#status')).toContainText('restarted');
  expect(after.constraints).toEqual(before.constraints);
  expect(after.mesh.name).toBe('spot.obj');

  // The replacement worker has the mesh again (reloaded by the client): the constrained solve works.
  const solved = await solveAndWait(page);
  expect(solved.result.alignment).toHaveLength(1);
  expect(solved.result.alignment[0].angle_deg).toBeLessThan(1);
  expect(solved.result.index_sum).toBeCloseTo(2, 9);
  expect(errors).toEqual([]);
});

test('the app requests only its own assets, and both pages carry a Content-Security-Policy', async ({ page, baseURL }) => {
  const origin = new URL(baseURL).origin;
  const foreign = [];
  page.on('request', (r) => {
    const u = new URL(r.url());
    if (u.protocol !== 'data:' && u.protocol !== 'blob:' && u.origin !== origin) foreign.push(r.url());
  });
  await openApp(page, '?mesh=bob_small');
  await solveAndWait(page);
  expect(foreign).toEqual([]);
  for (const path of ['/', '/embed/']) {
    await page.goto(path);
    const csp = await page.locator('meta[http-equiv="Content-Security-Policy"]').getAttribute('content');
    expect(csp, `${path} has a CSP`).toBeTruthy();
    expect(csp).toMatch(/default-src 'self'/);
    expect(csp).not.toMatch(/'unsafe-eval'/);  // 'wasm-unsafe-eval' (compiling the wasm) is allowed
  }
  expect(foreign).toEqual([]);
});

test('the app is cross-origin isolated and solves on the threaded module; the embed page is not, and its viewers run the single one', async ({ page }) => {
  const errors = collectErrors(page);
  await openApp(page, '?mesh=bob_small');
  expect(await page.evaluate(() => crossOriginIsolated)).toBe(true);
  await solveAndWait(page);
  const s = await state(page);
  expect(s.solverBuild).toBe('threads');
  await expect(page.locator('#solver-build')).toHaveText('(wasm, 2 threads)');
  await page.goto('/embed/');
  expect(await page.evaluate(() => crossOriginIsolated)).toBe(false);   // embed.spec.js solves there
  expect(errors).toEqual([]);
});
