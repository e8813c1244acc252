// Entry point: start the App, and expose a read-only view of its state for the browser tests.
import { App } from './app.js';

const app = new App(document);
Object.defineProperty(window, '__metricframe', {
  value: Object.freeze({
    get state() { return app.snapshot(); },                 // plain data, a fresh copy each read
    get status() { return { busy: app.busy, error: app.error, solves: app.solves, loads: app.loads }; },   // cheap, for polling
    faceScreenPosition: (f) => app.viewer.faceScreenPosition(f),   // {x, y} in CSS pixels
    faceAt: (x, y) => { const hit = app.viewer.pick(x, y); return hit ? hit.face : null; },
    // The shader programs compiled so far (type and cache key), for the long-task diagnostics.
    programs: () => (app.viewer.renderer.info.programs || []).map((p) => ({ name: p.name, key: p.cacheKey })),
    // The selected curve's point handles as {x, y} client positions (CSS pixels); [] without one.
    curveHandles: () => (app.tools.handles ? app.tools.handles.points.map((p) => app.viewer.worldToScreen(p)) : []),
    // Test hook: the longest last solve (s) that auto re-solve still repeats after every edit.
    setCheapSolveSeconds: (x) => { app.cheapSolveSeconds = Number(x); app.render(); },
    // The number of constraint drawables per kind in the scene (what the user sees).
    constraintDrawables: () => app.viewer.constraintDrawables(),
  }),
});
app.start();
