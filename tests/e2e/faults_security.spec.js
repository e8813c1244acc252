// Browser faults and the app's network / CSP rules (issue 8): a crashed solver worker is replaced,
// the page says what happened, the design survives and the next solve works; the app requests
// nothing but its own assets; both pages carry a Content-Security-Policy.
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
  const workers = page.workers();
  expect(workers.length).toBeGreaterThan(0);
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
