// Extended browser tests on the shared meshes (../shared/meshes beside the repository; defined only
// when that folder exists, like the native tests' testMeshes(MeshSet)):
//   * igea (268,686 faces): load through the file picker and first frame — the issue's target is 3 s —
//     then a short orbit with the mouse, reporting frame intervals and render() times (reported as
//     annotations and on the console, never asserted: timings on a shared 2-core machine are noise).
//   * Fig. 8 of the paper by hand on fandisk: feature curves from the dihedral slider, a few directions,
//     two scale regions painted with the brush, quads at a coarse density; solved, the quads checked
//     (count, manifold) and the quality the page shows reported.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp } from './helpers.js';

const sharedMeshes = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../../shared/meshes');
const have = (name) => fs.existsSync(path.join(sharedMeshes, name));
const median = (xs) => { const s = xs.slice().sort((a, b) => a - b); return s.length ? s[s.length >> 1] : NaN; };
const report = (what, text) => { console.log(`[extended] ${what}: ${text}`); test.info().annotations.push({ type: what, description: text }); };

// Loads a shared mesh through the file input like a user; → ms from the pick to the first frame drawn.
async function loadShared(page, name) {
  const t0 = await page.evaluate(() => performance.now());
  await page.setInputFiles('#file-input', path.join(sharedMeshes, name));
  await page.waitForFunction((n) => {
    const s = window.__metricframe.state;
    return s.busy === null && (s.error !== null || (s.mesh?.name === n && s.loadTimes && s.frameLog.some((f) => f.at > s.loadTimes.started_at)));
  }, name, { timeout: 120_000 });
  const s = await state(page);
  expect(s.error, `${name} loads`).toBeNull();
  const first = s.frameLog.find((f) => f.at > s.loadTimes.started_at);
  return { ms: first.at - t0, state: s, first };
}

// Orbit: press on the model and drag in small steps, ~60 moves a second; every move asks for one frame.
async function orbit(page, midShot = null) {
  const framesBefore = (await state(page)).frames;
  const box = await page.locator('#viewport canvas').boundingBox();
  const x = box.x + box.width / 2, y = box.y + box.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 24; i++) { await page.mouse.move(x + 8 * i, y + 2 * i); await page.waitForTimeout(16); }
  if (midShot) await page.screenshot({ path: midShot });   // what the user sees while dragging
  await page.mouse.up();
  await page.waitForTimeout(300);
  const after = await state(page);
  const log = after.frameLog.slice(-(after.frames - framesBefore));
  expect(log.length, 'the orbit drew frames').toBeGreaterThan(5);
  const intervals = log.slice(1).map((f, i) => f.at - log[i].at);
  const renders = log.map((f) => f.render_ms);
  return { log, intervals, renders, frames: log.length, median: median(intervals), max: Math.max(...intervals), standInFaces: after.standInFaces };
}

if (have('igea.obj')) {
  test('igea (268k faces): load and first frame, then orbit frame times', async ({ page }) => {
    const errors = collectErrors(page);
    await openApp(page, '?mesh=cube');
    const baseline = await orbit(page);   // the same orbit on the 12-triangle cube: this machine's floor
    report('cube orbit (baseline)', `${baseline.frames} frames; interval median ${baseline.median.toFixed(1)} ms, max ${baseline.max.toFixed(1)} ms`);
    await page.evaluate(() => {
      window.__longTasks = [];
      new PerformanceObserver((list) => { for (const e of list.getEntries()) window.__longTasks.push(e.duration); }).observe({ type: 'longtask' });
    });
    const { ms, state: s, first } = await loadShared(page, 'igea.obj');
    expect(s.mesh.faces).toBe(268686);
    const lt = s.loadTimes;
    report('igea load', `${(ms / 1000).toFixed(2)} s from the file pick to the first frame (worker ${lt.worker_ms.toFixed(0)} ms, ` +
      `face info ${lt.info_ms.toFixed(0)} ms, scene ${lt.draw_ms.toFixed(0)} ms, first render() ${first.render_ms.toFixed(0)} ms)`);
    const loadTasks = await page.evaluate(() => window.__longTasks.splice(0));

    const o = await orbit(page, 'tests/e2e/screenshots/igea-orbit.png');
    const intervals = o.intervals, renders = o.renders, log = o.log;
    const orbitTasks = await page.evaluate(() => window.__longTasks.splice(0));
    report('igea orbit', `${log.length} frames; interval median ${median(intervals).toFixed(1)} ms, max ${Math.max(...intervals).toFixed(1)} ms; ` +
      `render() median ${median(renders).toFixed(1)} ms, max ${Math.max(...renders).toFixed(1)} ms; long tasks during load ` +
      `${loadTasks.length} (max ${Math.max(0, ...loadTasks).toFixed(0)} ms), during orbit ${orbitTasks.length} (max ${Math.max(0, ...orbitTasks).toFixed(0)} ms)`);
    // A second drag: the stand-in the first one settled on (it steps coarser while frames are slow).
    const again = await orbit(page);
    report('igea orbit again', `${again.frames} frames; interval median ${again.median.toFixed(1)} ms, max ${again.max.toFixed(1)} ms; ` +
      `stand-in ${o.standInFaces} faces after the first drag, ${again.standInFaces} after the second`);
    expect(again.standInFaces, 'a big mesh orbits as a stand-in').toBeGreaterThan(0);
    expect(again.standInFaces, 'the stand-in is coarser than the mesh').toBeLessThan(s.mesh.faces / 5);
    await page.screenshot({ path: 'tests/e2e/screenshots/igea.png' });
    expect(errors).toEqual([]);
  });
}

// The paper's Fig. 8 on fandisk, by hand: everything through the page's controls with the mouse and
// keyboard, as a user would do it, then solved to quads (about 22 s in the page on 2 cores, 2026-12-13:
// metric 17 s, parameterization 2.3 s, extraction 0.3 s; 738 quads). Cancelling a running solve is field.spec.js's.
const kFandiskQuads = 800;            // coarse enough that the two regions' sizes stay visible
const kFandiskTimeoutMs = 10 * 60_000;
if (have('fandisk.off')) {
  test('Fig. 8 by hand on fandisk: feature curves, directions, two scale regions, quads', async ({ page }) => {
    test.setTimeout(kFandiskTimeoutMs + 150_000);
    const errors = collectErrors(page);
    await openApp(page, '?mesh=cube');
    const { state: s0 } = await loadShared(page, 'fandisk.off');
    expect(s0.mesh.faces).toBe(14454);

    // As a new user finds them: every control below is reached by its visible label or name (a control
    // without one would fail here), and the help overlay has the steps.
    await page.getByRole('button', { name: 'Help' }).click();
    await expect(page.locator('#help')).toContainText('Feature curves');
    await expect(page.locator('#help')).toContainText('fallback');
    await page.keyboard.press('Escape');
    // Feature curves: show them, drag the dihedral slider's thumb from 45° down to about 30°, turn them on.
    await page.getByLabel('Show detected features').click();
    await page.waitForFunction(() => window.__metricframe.state.features?.angle === 45);
    const slider = await page.getByLabel('Dihedral ≥').boundingBox();
    const at = (deg) => slider.x + 8 + (slider.width - 16) * (deg - 5) / (90 - 5);   // thumb centre at a value (8 px thumb half-width)
    await page.mouse.move(at(45), slider.y + slider.height / 2);
    await page.mouse.down();
    for (let i = 1; i <= 6; i++) await page.mouse.move(at(45 - 15 * i / 6), slider.y + slider.height / 2);
    await page.mouse.up();
    await page.waitForFunction(() => window.__metricframe.state.features?.angle < 40);
    let s = await state(page);
    expect(s.features.angle).toBeGreaterThanOrEqual(25);
    expect(s.features.edges, 'fandisk has sharp edges').toBeGreaterThan(100);
    await page.getByLabel('Feature curves').click();
    expect((await state(page)).design.auto.features).toBe(true);

    // Visible faces spread over the screen (from the app's own picking).
    const spots = await page.evaluate(() => {
      const api = window.__metricframe;
      const r = document.querySelector('#viewport canvas').getBoundingClientRect();
      const out = [];
      for (const [fx, fy] of [[0.42, 0.42], [0.58, 0.45], [0.5, 0.6], [0.38, 0.58], [0.62, 0.6], [0.45, 0.35]]) {
        const x = r.left + fx * r.width, y = r.top + fy * r.height;
        const ok = [[0, 0], [12, 0], [-12, 0], [0, 12], [0, -12]].every(([dx, dy]) => api.faceAt(x + dx, y + dy) !== null);
        out.push(ok ? { x, y, face: api.faceAt(x, y) } : null);
      }
      return out;
    });
    const usable = spots.filter(Boolean);
    expect(usable.length, 'enough of fandisk is under the probes').toBeGreaterThanOrEqual(4);

    // A few directions (D, then drags); the last two probes are for the scale regions.
    const dirSpots = usable.slice(0, Math.min(3, usable.length - 2));
    const brushSpots = usable.slice(-2);
    await page.getByRole('radio', { name: 'Direction' }).check();
    for (const p of dirSpots) {
      await page.mouse.move(p.x, p.y);
      await page.mouse.down();
      for (let i = 1; i <= 8; i++) await page.mouse.move(p.x + 5 * i, p.y + 1.5 * i);
      await page.mouse.up();
    }
    s = await state(page);
    expect(s.constraints.filter((c) => c.kind === 'direction').length).toBe(dirSpots.length);

    // Two scale regions with the brush: larger quads (s = 2) and smaller ones (s = 0.5).
    await page.getByRole('radio', { name: 'Scale brush' }).check();
    await page.getByLabel('Radius (% of size)').fill('7');
    await page.getByLabel('Radius (% of size)').press('Tab');
    for (const [p, size] of [[brushSpots[0], '2'], [brushSpots[1], '0.5']]) {
      await page.locator('.tool-options[data-tool="brush"]').getByLabel('Size s').fill(size);
      await page.mouse.move(p.x, p.y);
      await page.mouse.down();
      for (let i = 1; i <= 5; i++) await page.mouse.move(p.x + 4 * i, p.y + 2 * i);
      await page.mouse.up();
    }
    s = await state(page);
    const scales = s.constraints.filter((c) => c.kind === 'scale');
    expect(scales.map((c) => c.s).sort()).toEqual([0.5, 2]);
    for (const c of scales) expect(c.faces.length).toBeGreaterThan(5);

    // Coarse quads, then solve (Ctrl+Enter).
    await page.getByLabel('Quads ≈').fill(String(kFandiskQuads));
    await page.getByLabel('Quads ≈').press('Tab');
    await page.getByLabel('Quads (parameterize + extract)').click();
    expect((await state(page)).design.parameters.target_quads).toBe(kFandiskQuads);
    await page.keyboard.press('o');
    const t0 = Date.now();
    await page.getByRole('button', { name: 'Solve', exact: true }).click();
    await page.waitForFunction(() => { const x = window.__metricframe.state; return x.busy === null && (x.result || x.error); },
      null, { timeout: kFandiskTimeoutMs, polling: 2000 });
    s = await state(page);
    expect(s.error, 'the solve succeeds').toBeNull();
    const seconds = (Date.now() - t0) / 1000;
    const q = s.result.report.quads;
    expect(s.result.quad_count).toBeGreaterThan(0);
    const shown = await page.locator('#result-stats').innerText();
    const status = await page.locator('#quad-status').innerText();
    report('fandisk Fig. 8', `${seconds.toFixed(1)} s solve (page); ${s.result.quad_count} quads; ` +
      `timings ${JSON.stringify(s.result.timings)}; quad status: ${status.replace(/\s*\n\s*/g, ' | ')}; quality shown: ${shown.replace(/\s*\n\s*/g, ' | ')}`);
    // The page says what the quads are; when they are the fallback (or holes remain), or curves are
    // off the quad edges, it offers a finer density beyond the ones the solver tried (quad_status.js),
    // as a button.
    const remeshed = q.repairs.some((x) => x.kind === 'remeshed_component');
    const level = q.problems.length || !q.pure_quad ? 'holes' : remeshed ? 'fallback' : q.repairs.length ? 'repaired' : 'ok';
    await expect(page.locator('#quad-status')).toHaveAttribute('data-level', level);
    if (level === 'fallback' || level === 'holes') {
      const tried = Math.round(kFandiskQuads * 2 ** (q.density_retries || 0));
      await expect(page.locator('#quad-status')).toContainText(`tried up to ${tried} quads`);
      const suggest = Number((await page.locator('#quad-suggest').innerText()).match(/≈ (\d+)/)[1]);
      expect(suggest).toBeGreaterThan(tried);
    } else {
      // A clean or repaired grid offers one only when curves are off the quad edges.
      await expect(page.locator('#quad-suggest')).toHaveCount(q.curve_gaps > 0 ? 1 : 0);
    }
    // The design made by hand and the report, for reproducing the run with the CLI (metricframe solve
    // fandisk.off --design fandisk-fig8-design.json --quads).
    fs.mkdirSync('build/e2e-results', { recursive: true });
    fs.writeFileSync('build/e2e-results/fandisk-fig8-design.json', JSON.stringify(s.design, null, 1));
    fs.writeFileSync('build/e2e-results/fandisk-fig8-report.json', JSON.stringify(s.result.report, null, 1));
    expect(q.count).toBe(s.result.quad_count);
    expect(q.manifold, 'the quad mesh is manifold (holes, if any, are reported)').toBe(true);
    // The design's quads are the field's grid: pure, closed like fandisk, no component remeshed, and
    // repair patches are local — at most a tenth of the quads (a patch replaces the grid there).
    expect(level, `field-aligned quads, not the fallback: ${status}`).toMatch(/^(ok|repaired)$/);
    expect(q.pure_quad).toBe(true);
    expect(q.closed).toBe(true);
    expect(q.repaired_quads).toBeLessThanOrEqual(0.1 * q.count);
    // The design is intact after the solve: features, directions, both regions, the density.
    expect(s.design.auto.features).toBe(true);
    expect(s.design.directions).toHaveLength(dirSpots.length);
    expect(s.design.scales.map((x) => x.s).sort()).toEqual([0.5, 2]);
    expect(s.design.parameters.target_quads).toBe(kFandiskQuads);
    await page.locator('#view-quads').check();
    await page.waitForTimeout(300);
    await page.screenshot({ path: 'tests/e2e/screenshots/fandisk-fig8.png' });
    expect(errors).toEqual([]);
  });
}

// The quad status's "Solve with Quads ≈ N" button, on a mesh whose coarse grid cannot be the field's:
// hele_shaw's fingers are narrower than a cell at 150 quads, so the solver's grids (150, then ×2 per
// retry) fold and it falls back to the remesh. The button must set the density it names, solve again
// with quads, and give a finer grid (a smaller spacing h: h ∝ 1/√N for the same metric).
if (have('hele_shaw.obj')) {
  test('a fallback offers a finer density; its button sets it and solves again', async ({ page }) => {
    test.setTimeout(240_000);
    const errors = collectErrors(page);
    await openApp(page, '?mesh=cube');
    const { state: s0 } = await loadShared(page, 'hele_shaw.obj');
    expect(s0.mesh.faces).toBe(5355);
    await page.getByLabel('Boundary').check();
    await page.getByLabel('Quads ≈').fill('150');
    await page.getByLabel('Quads ≈').press('Tab');
    await page.getByLabel('Quads (parameterize + extract)').check();
    const solved = () => page.waitForFunction(() => { const x = window.__metricframe.state; return x.busy === null && (x.result || x.error); },
      null, { timeout: 120_000, polling: 500 });
    await page.getByRole('button', { name: 'Solve', exact: true }).click();
    await solved();
    let s = await state(page);
    expect(s.error, 'the solve succeeds').toBeNull();
    const first = s.result.report.quads;
    await expect(page.locator('#quad-status')).toHaveAttribute('data-level', /^(fallback|holes)$/);
    const button = page.locator('#quad-suggest');
    const suggest = Number((await button.innerText()).match(/≈ (\d+)/)[1]);
    expect(suggest).toBeGreaterThan(Math.round(150 * 2 ** (first.density_retries || 0)));
    await button.click();
    await page.waitForFunction((g) => { const x = window.__metricframe.state; return x.busy === null && x.result?.report?.quads?.grid_spacing !== g; },
      first.grid_spacing, { timeout: 120_000, polling: 500 });
    s = await state(page);
    expect(s.error).toBeNull();
    expect(s.design.parameters.target_quads, 'the density it named').toBe(suggest);
    const second = s.result.report.quads;
    expect(second.grid_spacing, 'a finer grid').toBeLessThan(first.grid_spacing);
    expect(second.pure_quad).toBe(true);
    report('hele_shaw fallback', `150 → ${first.count} quads (${first.density_retries} retries); button ≈ ${suggest} → ${second.count} quads, ` +
      `status ${await page.locator('#quad-status').getAttribute('data-level')}`);
    expect(errors).toEqual([]);
  });
}

// A result whose map lives on a refinement of the input (plate_holes: its top and bottom are fans of
// slivers the map cannot bend in, so the solver splits them for the parameterization). The
// checkerboard and the field's glyphs are drawn on the refined mesh, the UV export writes that mesh (as
// the CLI's --out-uv), and a click on the checker view still picks an input face.
if (have('plate_holes.obj')) {
  test('a map on the refined mesh: checkerboard, glyphs, UV export and picking', async ({ page }) => {
    test.setTimeout(240_000);
    const errors = collectErrors(page);
    await openApp(page, '?mesh=cube');
    const { state: s0 } = await loadShared(page, 'plate_holes.obj');
    const F = s0.mesh.faces;
    await page.getByLabel('Curvature (principal directions)').check();
    await page.getByLabel('Feature curves').check();
    await page.getByLabel('Quads (parameterize + extract)').check();
    await page.getByRole('button', { name: 'Solve', exact: true }).click();
    await page.waitForFunction(() => { const x = window.__metricframe.state; return x.busy === null && (x.result || x.error); },
      null, { timeout: 200_000, polling: 500 });
    const s = await state(page);
    expect(s.error, 'the solve succeeds').toBeNull();
    const q = s.result.report.quads;
    expect(q.refined_faces, 'the input was refined for the parameterization').toBeGreaterThan(0);
    expect(s.result.uv_on_refined_mesh).toBe(true);
    expect(s.result.uv_faces, 'uv per corner of the refined faces').toBe(q.map_faces);
    expect(q.map_faces).toBeGreaterThan(F);
    // The uv is the map's, not zeros: integer iso-lines cross the surface, so the corners span many cells.
    expect(s.result.uv_span, 'the uv spans several grid cells').toBeGreaterThan(4);
    // The repair patches are drawn as their own quads (on this CAD mesh the input faces under them are
    // slivers across the plate, far larger than the patches).
    expect((await state(page)).quadIssues).toEqual({ repaired: q.repaired_quads, problems: (q.problems || []).flatMap((p) => p.faces).length,
      curveGaps: q.curve_gaps, repairedAs: 'quads' });
    await page.screenshot({ path: 'tests/e2e/screenshots/plate_holes-quads.png' });
    // The field's glyphs sit on the refined faces (the input's slivers would each get one glyph, long
    // lines across the plate), each with its input face's vectors.
    expect((await state(page)).glyphSamples).toEqual({ on: 'refined', faces: q.map_faces });
    await page.uncheck('#view-quad-issues');   // the field alone, without the repair patches
    expect((await state(page)).views.quadIssues).toBe(false);
    await page.screenshot({ path: 'tests/e2e/screenshots/plate_holes-field.png' });
    await page.check('#view-quad-issues');
    await page.selectOption('#surface-mode', 'checker');
    expect((await state(page)).surfaceMode).toBe('checker');
    await page.screenshot({ path: 'tests/e2e/screenshots/plate_holes-checker.png' });
    // Picking on the refined surface names an input face.
    // (At face 0's centroid on screen: a face of the input is there, face 0 or one in front of it.)
    const face = await page.evaluate(() => { const p = window.__metricframe.faceScreenPosition(0); return window.__metricframe.faceAt(p.x, p.y); });
    expect(face, 'the model is under face 0\'s centroid').not.toBeNull();
    expect(Number.isInteger(face) && face >= 0 && face < F, `face ${face} is an input face`).toBe(true);
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-uv')]);
    const text = fs.readFileSync(await download.path(), 'utf8');
    expect(text.split('\n').filter((l) => l.startsWith('f ')).length).toBe(q.map_faces);
    expect(text.split('\n').filter((l) => l.startsWith('vt ')).length).toBe(3 * q.map_faces);
    report('plate_holes refined map', `${F} → ${q.map_faces} faces for the map, ${q.count} quads, status ${await page.locator('#quad-status').getAttribute('data-level')}`);
    expect(errors).toEqual([]);
  });
}
