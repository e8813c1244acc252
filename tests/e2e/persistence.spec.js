// End to end: work is never lost. A drawn constraint is saved as a design file (download checked), the
// session is autosaved in browser storage and offered back after a reload, and restored exactly; a bad
// design file gives a readable message and leaves the design as it was; the help overlay opens with ?
// and closes with Escape, lists every tool and shortcut, and each key does what it says; auto re-solve
// runs when cheap and waits for Solve when not; a mesh URL parameter that is not http(s) is refused by name.
import fs from 'node:fs';
import { test, expect } from '@playwright/test';
import { collectErrors, state, openApp, visibleFaceNearCentre, drag, solveAndWait } from './helpers.js';

test('save design, autosave → reload → restore, save → reload → load, bad design file, auto re-solve, help overlay and shortcuts', async ({ page }) => {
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

  // Save → reload → load: discard the offered session, then load the saved file through "Load design…".
  const savedPath = await download.path();
  await page.reload();
  await page.waitForFunction(() => window.__metricframe?.state.loads > 0 && window.__metricframe.state.busy === null);
  expect((await state(page)).restoreOffered).toBe(true);
  await page.click('#restore-no');
  await expect(page.locator('#restore-banner')).toBeHidden();
  expect((await state(page)).constraints).toEqual([]);
  await page.setInputFiles('#design-input', { name: 'bob_small-design.json', mimeType: 'application/json', buffer: fs.readFileSync(savedPath) });
  await page.waitForFunction(() => window.__metricframe.state.constraints.length === 1);
  s = await state(page);
  expect(s.constraints[0]).toMatchObject({ kind: 'direction', face: drawn.face, direction: drawn.direction });
  expect(s.message).toMatch(/Loaded the design bob_small-design\.json: 1 constraints/);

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
  expect(s.autoSolveCheap).toBe(true);
  // On demand when not cheap: once a solve counts as expensive (here: any solve longer than 0 s, through
  // the test hook; in use, a mesh over 30k faces or a last solve over 3 s), an edit does not re-solve —
  // the result is marked stale and the page says to press Solve; Solve then answers the new design.
  await page.evaluate(() => window.__metricframe.setCheapSolveSeconds(0));
  expect((await state(page)).autoSolveCheap).toBe(false);
  await expect(page.locator('#auto-solve-note')).toContainText('press Solve');
  const solvesBefore = (await state(page)).solves;
  await page.click('#undo');                               // an edit: the second direction goes
  await page.waitForTimeout(600);                          // more than the auto re-solve's 250 ms delay
  s = await state(page);
  expect(s.solves).toBe(solvesBefore);
  expect(s.result.stale).toBe(true);
  expect(s.message).toMatch(/Design changed\. The last solve took .* s, too long to re-run on every edit: press Solve/);
  await expect(page.locator('#result-stats')).toContainText('design changed: solve again');
  s = await solveAndWait(page);
  expect(s.result.stale).toBe(false);
  expect(s.result.alignment).toHaveLength(1);
  await page.evaluate(() => window.__metricframe.setCheapSolveSeconds(3));
  await page.uncheck('#auto-solve');

  // Help overlay: opened with ? (or the Help button), it lists every tool with its key and every
  // shortcut; each key listed does what the overlay says (checked here, or in the tests named).
  await page.locator('body').press('?');
  await expect(page.locator('#help')).toBeVisible();
  const rows = await page.locator('#help tr').evaluateAll((trs) => trs.map((tr) => [tr.querySelector('th').textContent.trim(), tr.querySelector('td').textContent.trim()]));
  const helpRow = (key) => rows.find(([k]) => k === key);
  const tools = await page.locator('.tools label').evaluateAll((ls) => ls.map((l) => ({ key: l.title, name: l.textContent.trim(), value: l.querySelector('input').value })));
  expect(tools.length).toBe(5);
  for (const t of tools) {
    const row = helpRow(t.key);
    expect(row, `the help lists the ${t.name} tool's key ${t.key}`).toBeTruthy();
    expect(row[1].toLowerCase(), `the ${t.key} row names the ${t.name} tool`).toContain(t.name.toLowerCase().split(' ').pop());
  }
  for (const key of ['Ctrl+Z / Ctrl+Shift+Z', 'Ctrl+Enter', 'Ctrl+S', 'Escape', '?', 'Delete / Backspace', 'Edit a curve', 'Edit a constraint']) {
    expect(helpRow(key), `the help lists ${key}`).toBeTruthy();
  }
  expect(helpRow('Ctrl+Z / Ctrl+Shift+Z')[1]).toContain('Ctrl+Y');
  await expect(page.locator('#help .help-steps li')).toHaveCount(7);
  await page.keyboard.press('Escape');
  await expect(page.locator('#help')).toBeHidden();
  // The tool keys.
  for (const t of tools) {
    await page.keyboard.press(t.key.toLowerCase());
    expect((await state(page)).tool, `${t.key} picks ${t.name}`).toBe(t.value);
  }
  await page.keyboard.press('o');
  // Ctrl+Y redoes; Backspace deletes the selected constraint; Ctrl+S saves; Ctrl+Enter solves; Escape
  // drops the selection. (Ctrl+Z / Ctrl+Shift+Z: field.spec.js, curve_edit.spec.js; Escape cancelling a
  // solve: field.spec.js.)
  await page.click('#undo');
  expect((await state(page)).constraints).toHaveLength(0);
  await page.keyboard.press('Control+y');
  expect((await state(page)).constraints).toHaveLength(1);
  await page.locator('#constraint-list li').first().click();
  expect((await state(page)).selected).not.toBeNull();
  await page.keyboard.press('Escape');
  expect((await state(page)).selected).toBeNull();
  await page.locator('#constraint-list li').first().click();
  await page.keyboard.press('Backspace');
  expect((await state(page)).constraints).toHaveLength(0);
  await page.keyboard.press('Control+y');   // nothing to redo: the delete was the last edit
  await page.keyboard.press('Control+z');
  expect((await state(page)).constraints).toHaveLength(1);
  const [saved2] = await Promise.all([page.waitForEvent('download'), page.keyboard.press('Control+s')]);
  expect(saved2.suggestedFilename()).toBe('bob_small-design.json');
  // Ctrl+Enter solves — here with the automatic curvature constraints on (the toggle reaches the
  // solver: the metric stage runs) and N = 6 (the field is a 6-RoSy; bob's indices still sum to χ = 0).
  await page.check('#auto-curvature');
  await page.selectOption('#symmetry', '6');
  await page.locator('body').click({ position: { x: 5, y: 5 } });   // keys go to the page, not the select
  const solvesNow = (await state(page)).solves;
  await page.keyboard.press('Control+Enter');
  await page.waitForFunction((n) => window.__metricframe.status.solves > n && window.__metricframe.status.busy === null, solvesNow);
  s = await state(page);
  expect(s.error).toBeNull();
  expect(s.result.symmetry).toBe(6);
  expect(s.result.report.metric, 'curvature constraints: the metric stage ran').toBeTruthy();
  expect(s.result.index_sum).toBeCloseTo(0, 9);
  await page.selectOption('#symmetry', '4');
  await page.uncheck('#auto-curvature');
  await page.click('#help-button');
  await expect(page.locator('#help')).toBeVisible();
  await page.screenshot({ path: 'tests/e2e/screenshots/help.png' });
  await page.click('#help-close');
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
