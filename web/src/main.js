// Entry point: start the App, and expose a read-only view of its state for the browser tests.
import { App } from './app.js';

const app = new App(document);
Object.defineProperty(window, '__metricframe', {
  value: Object.freeze({
    get state() { return app.snapshot(); },                 // plain data, a fresh copy each read
    faceScreenPosition: (f) => app.viewer.faceScreenPosition(f),   // {x, y} in CSS pixels
    faceAt: (x, y) => { const hit = app.viewer.pick(x, y); return hit ? hit.face : null; },
  }),
});
app.start();
