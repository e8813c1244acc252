// Shared steps of the browser tests: open the app on a mesh, collect console/page errors, find a face
// to draw on, read the app's test state (window.__metricframe.state: plain data).
import { expect } from '@playwright/test';

// Every console error and uncaught page error, so a test can assert there were none.
export function collectErrors(page) {
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  return errors;
}

export const state = (page) => page.evaluate(() => window.__metricframe.state);

export async function openApp(page, query) {
  await page.goto(`/${query}`);
  await page.waitForFunction(() => window.__metricframe && window.__metricframe.state.busy === null
    && (window.__metricframe.state.loads > 0 || window.__metricframe.state.error !== null));
  const s = await state(page);
  expect(s.error, 'the example mesh loads').toBeNull();
  return s;
}

// A visible face near the canvas centre: the face nearest the centre (by its centroid's projection)
// whose centroid's screen position hits that very face, well inside the silhouette.
export async function visibleFaceNearCentre(page) {
  return page.evaluate(() => {
    const api = window.__metricframe;
    const F = api.state.mesh.faces;
    const r = document.querySelector('canvas').getBoundingClientRect();
    const cx = r.left + r.width / 2, cy = r.top + r.height / 2;
    const faces = [];
    for (let f = 0; f < F; f++) {
      const p = api.faceScreenPosition(f);
      faces.push({ face: f, x: p.x, y: p.y, d: Math.hypot(p.x - cx, p.y - cy) });
    }
    faces.sort((a, b) => a.d - b.d);
    // Visible, and so are points 10 px around it (not on a silhouette, where a drag would miss).
    const near = (p) => [[0, 0], [10, 0], [-10, 0], [0, 10], [0, -10]].every(([dx, dy]) => api.faceAt(p.x + dx, p.y + dy) !== null);
    return faces.slice(0, 400).find((p) => api.faceAt(p.x, p.y) === p.face && near(p)) || null;
  });
}

// Press at (x, y), drag by (dx, dy) in small steps, release.
export async function drag(page, x, y, dx, dy) {
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 8; i++) await page.mouse.move(x + dx * i / 8, y + dy * i / 8);
  await page.mouse.up();
}

export async function solveAndWait(page) {
  const before = (await state(page)).solves;
  await page.click('#solve');
  // Polls the cheap status, not the full state (a full copy per frame would itself load the main thread
  // that the views test watches for long tasks).
  await page.waitForFunction((n) => {
    const s = window.__metricframe.status;
    return s.busy === null && (s.solves > n || s.error !== null);
  }, before, { timeout: 150_000, polling: 100 });
  const s = await state(page);
  expect(s.error, 'the solve succeeds').toBeNull();
  return s;
}
