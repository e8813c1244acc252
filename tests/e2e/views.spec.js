// End to end: a design file loaded through "Load design…" (examples/designs/bob-scales.json: two scale
// regions on bob), solved with quads; then every view toggled with a screenshot of each (metric
// ellipses, size heatmap with its legend, per-face size / angle error heatmaps, parameterization
// checkerboard, quad overlay, quads only),
// streamlines of both frame directions, the convergence plot and the timings; the three exports downloaded and their contents checked.
// The main thread's long tasks during the solve are measured (a PerformanceObserver) and printed.
import fs from 'node:fs';
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, solveAndWait } from './helpers.js';

const shot = (page, name) => page.waitForTimeout(150).then(() => page.screenshot({ path: `tests/e2e/screenshots/${name}` }));

async function downloadText(page, selector) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return { name: download.suggestedFilename(), text: fs.readFileSync(await download.path(), 'utf8') };
}

test('views of a solved design: metric, heatmap, checkerboard, quads; convergence; exports', async ({ page }) => {
  const errors = collectErrors(page);
  const s0 = await openApp(page, '?mesh=bob_small');
  const F = s0.mesh.faces;
  await page.setInputFiles('#design-input', 'examples/designs/bob-scales.json');
  await page.waitForFunction(() => window.__metricframe.state.constraints.length > 0);
  let s = await state(page);
  const file = JSON.parse(fs.readFileSync('examples/designs/bob-scales.json', 'utf8'));
  expect(s.constraints.filter((c) => c.kind === 'scale').map((c) => c.s)).toEqual(file.scales.map((x) => x.s));
  expect(s.design.parameters.target_quads).toBe(file.parameters.target_quads);

  // Long tasks (> 50 ms) on the main thread while the worker solves.
  const programsBefore = await page.evaluate(() => window.__metricframe.programs());
  // How fast this machine runs JS right now (the long tasks scale with it): 10⁷ additions take ~10 ms on
  // an idle core of the machines this was written on.
  const calibrationMs = await page.evaluate(() => { const t = performance.now(); let x = 0; for (let i = 0; i < 1e7; i++) x += i; return (performance.now() - t) + 0 * x; });
  await page.evaluate(() => {
    window.__longTasks = [];
    new PerformanceObserver((list) => { for (const e of list.getEntries()) window.__longTasks.push({ at: Math.round(e.startTime), ms: Math.round(e.duration) }); })
      .observe({ type: 'longtask', buffered: false });
  });
  await page.check('#solve-quads');
  const clickedAt = Math.round(await page.evaluate(() => performance.now()));
  s = await solveAndWait(page);
  const longTasks = await page.evaluate(() => window.__longTasks);
  const longSummary = `long tasks during solve + draw: ${longTasks.length}, max ${Math.max(0, ...longTasks.map((e) => e.ms))} ms` +
    ` (all, start ms → duration: ${longTasks.map((e) => `${e.at}→${e.ms}`).join(', ') || 'none'}); main-thread steps after the answer (ms): ${JSON.stringify(s.result.draw_ms)};` +
    ` solve clicked at ${clickedAt} ms;` +
    ` frames after the answer: render() ${s.frameLog.slice(-5).map((f) => f.render_ms.toFixed(0)).join(', ')} ms; calibration: 10⁷ additions ${calibrationMs.toFixed(0)} ms`;
  console.log(`[views] ${longSummary}`);
  const programsAfter = await page.evaluate(() => window.__metricframe.programs());
  const known = new Set(programsBefore.map((p) => p.key));
  const newPrograms = programsAfter.filter((p) => !known.has(p.key)).map((p) => p.name);
  console.log(`[views] shader programs compiled while solving: ${newPrograms.length} (${newPrograms.join(', ') || 'none: all were compiled while idle'})`);
  test.info().annotations.push({ type: 'long tasks', description: longSummary });

  const r = s.result;
  expect(r.has_metric).toBe(true);
  expect(r.quad_count).toBeGreaterThan(0);
  expect(r.quad_count).toBe(r.report.quads.count);
  expect(r.has_uv).toBe(true);
  // No refinement here: one glyph per input face (subsampled only above 20k faces).
  expect(s.glyphSamples).toEqual({ on: 'input', faces: s.mesh.faces });
  // The repair patches are drawn as their own quads (lime: the solver's quadPatch names them, as many
  // as the report's repaired_quads), the remaining problems on the input faces they name (charcoal:
  // palette.js); both are listed in the result panel.
  const facesOf = (list) => (list || []).flatMap((p) => p.faces);
  // The stretches of curve the quads do not follow (magenta tubes), one per gap the report names.
  expect(s.quadIssues).toEqual({ repaired: r.report.quads.repaired_quads, problems: facesOf(r.report.quads.problems).length,
    curveGaps: r.report.quads.curve_gaps, repairedAs: 'quads' });
  expect(r.report.quads.curve_gap_polylines.length).toBe(r.report.quads.curve_gaps);
  if (r.report.quads.repaired_regions) await expect(page.locator('#result-stats')).toContainText('repaired (lime)');
  for (const p of r.report.quads.problems) await expect(page.locator('#result-stats')).toContainText(p.kind);
  // The result panel says what the quads are, in words: repaired patches here (bob's two), else clean.
  const level = r.report.quads.problems.length ? 'holes'
    : r.report.quads.repairs.some((x) => x.kind === 'remeshed_component') ? 'fallback' : r.report.quads.repairs.length ? 'repaired' : 'ok';
  await expect(page.locator('#quad-status')).toBeVisible();
  await expect(page.locator('#quad-status')).toHaveAttribute('data-level', level);
  await expect(page.locator('#quad-status')).toContainText(level === 'ok' || level === 'repaired' ? 'field-aligned' : 'not');
  expect(s.quadStatus.level).toBe(level);
  // The "Colours" legend names each palette colour drawn: the scale regions, the glyphs, the repairs.
  const legendOf = async () => (await state(page)).layerLegend;
  let legend = await legendOf();
  expect(legend.some((x) => x.label === 'quad repair patch' && x.color === '#94d82d')).toBe(s.quadIssues.repaired > 0);
  expect(legend.some((x) => x.label === 'quad problem')).toBe(s.quadIssues.problems > 0);
  expect(legend.some((x) => x.label === 'curve off the quad edges' && x.color === '#ff00ee')).toBe(s.quadIssues.curveGaps > 0);
  if (r.report.quads.curve_gaps > 0) await expect(page.locator('#quad-status')).toContainText('not on quad edges');
  expect(legend.filter((x) => x.layer === 'glyphs').map((x) => x.color)).toEqual(['#1f2d3a', '#2f7a52']);
  const kinds = new Set(file.scales.map((x) => (x.s >= 1 ? 'scale region, s ≥ 1' : 'scale region, s < 1')));
  for (const k of kinds) expect(legend.some((x) => x.label === k)).toBe(true);
  await expect(page.locator('#layer-legend-items li')).toHaveCount(legend.length);
  // The singularity legend: one row per index present, counts summing to the singularities found.
  const singRows = await page.locator('#legend-items li').allInnerTexts();
  expect(singRows.length).toBe(Object.keys(r.singularities_by_index).length);
  expect(singRows.reduce((t, x) => t + Number(x.split('×')[1]), 0)).toBe(r.singularity_count);
  console.log(`[views] quads: ${r.quad_count}, repaired regions ${r.report.quads.repaired_regions} (${s.quadIssues.repaired} quads), problems ${r.report.quads.problems.length} (${s.quadIssues.problems} faces), curve gaps ${r.report.quads.curve_gaps} (${s.quadIssues.curveGaps} faces)`);
  // Gauss–Newton never increases the energy (it line-searches); the plot has one point per iteration + 1.
  expect(r.energy_history.length).toBe(r.report.metric.iterations + 1);
  for (let i = 1; i < r.energy_history.length; i++) expect(r.energy_history[i]).toBeLessThanOrEqual(r.energy_history[i - 1] * (1 + 1e-12));
  expect(s.convergencePoints, 'the plot draws every iteration').toBe(r.energy_history.length);
  for (const k of ['metric', 'field', 'parameterization', 'quads', 'total']) expect(r.timings[k]).toBeGreaterThanOrEqual(0);
  await expect(page.locator('#timings dt')).toHaveCount(Object.keys(r.timings).length);
  await expect(page.locator('#timings')).toContainText('parameterization');

  // Metric ellipses over the size heatmap, with its legend.
  await page.check('#view-ellipses');
  await page.uncheck('input[data-view="glyphs"]');
  await page.selectOption('#surface-mode', 'size');
  s = await state(page);
  expect(s.views).toMatchObject({ ellipses: true, glyphs: false });
  expect(s.surfaceMode).toBe('heatmap');
  await expect(page.locator('#heat-legend')).toBeVisible();
  await expect(page.locator('#heat-legend-title')).toHaveText(/Metric size/);
  await expect(page.locator('#heat-legend-items li')).toHaveCount(5);
  legend = await legendOf();
  expect(legend.some((x) => x.label === 'metric unit ellipses' && x.color === '#7b2cbf')).toBe(true);
  expect(legend.some((x) => x.layer === 'glyphs')).toBe(false);             // hidden layers leave the legend
  await shot(page, 'views-metric.png');

  // Per-face size error |l_g − l| / l of the metric against the two scale regions: exactly their faces
  // are coloured (the rest is the grey "no size constraint"), the legend is in %, and its top is at
  // least the report's mean S_δ (a face's value is the largest of its constraints' deviations, and S_δ
  // averages those same deviations, so max ≥ mean).
  await page.uncheck('input[data-view="constraints"]');     // the regions' translucent patches would tint it
  await page.selectOption('#surface-mode', 'size-error');
  s = await state(page);
  const scaleFaces = new Set(file.scales.flatMap((x) => x.faces));
  expect(s.surfaceMode).toBe('heatmap');
  expect(s.heatStats.constrained_faces).toBe(scaleFaces.size);
  expect(s.heatStats.max).toBeGreaterThanOrEqual(r.report.metric.size_deviation_pct * (1 - 1e-5));
  await expect(page.locator('#heat-legend-title')).toHaveText(/Size error/);
  await expect(page.locator('#heat-legend-items li')).toHaveCount(6);
  await expect(page.locator('#heat-legend-items li').first()).toHaveText(/%/);
  await expect(page.locator('#heat-legend-items li').last()).toHaveText(/no size constraint/);
  await shot(page, 'views-size-error.png');
  await page.check('input[data-view="constraints"]');
  // No angle constraint in this design: every face is grey.
  await page.selectOption('#surface-mode', 'angle-error');
  s = await state(page);
  expect(s.heatStats.constrained_faces).toBe(0);
  await expect(page.locator('#heat-legend-items li').first()).toHaveText(/°/);

  await page.selectOption('#surface-mode', 'anisotropy');
  await expect(page.locator('#heat-legend-title')).toHaveText(/anisotropy/);
  await page.uncheck('#view-ellipses');
  await page.selectOption('#surface-mode', 'checker');
  expect((await state(page)).surfaceMode).toBe('checker');
  await expect(page.locator('#heat-legend')).toBeHidden();
  await shot(page, 'views-checker.png');

  await page.selectOption('#surface-mode', 'plain');
  await page.check('#view-streamlines');
  expect((await state(page)).views.streamlines).toBe(true);
  await shot(page, 'views-streamlines.png');
  await page.uncheck('#view-streamlines');
  await page.check('#view-quads');
  expect((await legendOf()).some((x) => x.label === 'quad edges')).toBe(true);
  await shot(page, 'views-quads.png');
  await page.check('#view-quad-only');
  expect((await state(page)).views.quadOnly).toBe(true);
  await shot(page, 'views-quad-only.png');

  // Exports: quad OBJ (every face a quad, indices in range), UV OBJ (one vt per corner), field JSON.
  const q = await downloadText(page, '#export-quads');
  expect(q.name).toBe('bob_small-quads.obj');
  const qv = q.text.split('\n').filter((l) => l.startsWith('v ')).length;
  const qf = q.text.split('\n').filter((l) => l.startsWith('f '));
  expect(qf).toHaveLength(r.quad_count);
  for (const l of qf) {
    const ids = l.split(' ').slice(1).map(Number);
    expect(ids).toHaveLength(4);
    for (const i of ids) { expect(i).toBeGreaterThanOrEqual(1); expect(i).toBeLessThanOrEqual(qv); }
  }
  const uv = await downloadText(page, '#export-uv');
  expect(uv.text.split('\n').filter((l) => l.startsWith('vt ')).length).toBe(3 * F);
  expect(uv.text.split('\n').filter((l) => l.startsWith('f ')).length).toBe(F);
  const fj = await downloadText(page, '#export-field');
  const field = JSON.parse(fj.text);
  expect(field).toMatchObject({ format: 'metricframe-field', version: 1, symmetry: 4, faces: F });
  expect(field.vectors).toHaveLength(F);
  expect(field.metric).toHaveLength(F);
  expect(field.index_sum).toBeCloseTo(0, 9);    // bob is a torus: χ = 0

  // Warm start: solving the same design again starts Gauss–Newton from the last metric, so its first
  // energy is the last solve's final one (to rounding: the same metric evaluated again), not the
  // first solve's start, and it needs no more iterations.
  await page.uncheck('#solve-quads');
  const again = (await solveAndWait(page)).result.report.metric;
  const m0 = r.report.metric;
  console.log(`[views] warm start: energy ${m0.energy_initial} → ${m0.energy_final} in ${m0.iterations} its, then from ${again.energy_initial} in ${again.iterations} its`);
  expect(again.energy_initial).toBeLessThanOrEqual(m0.energy_final * (1 + 1e-6));
  expect(again.energy_initial).toBeLessThan(m0.energy_initial);
  expect(again.iterations).toBeLessThanOrEqual(m0.iterations);
  await expect(page.locator('#quad-status')).toBeHidden();               // no quads in this solve
  expect(errors).toEqual([]);
});
