// App: UI state of the design tool — which mesh (URL parameter, gallery, file picker, drag-and-drop,
// restored session), the design (DesignModel: every primitive, parameter and automatic constraint,
// with undo/redo), solve/cancel through the SolverClient (wasm in a Web Worker), the views and the
// readouts, save/load/autosave and exports. Drawing is the Viewer's job; solving is the wasm module's.
import { SolverClient } from '@metricframe/solver-client';
import { Viewer } from './viewer.js';
import { SurfaceTools } from './surface_tools.js';
import { DesignModel, kDefaultParams, kDefaultAutos, kParamRanges } from './design_model.js';
import { computeMeshInfo, angleToNearestVector, projectOntoFace, cross, norm } from './mesh_info.js';
import { kGallery, kDefaultMesh, galleryEntry } from './gallery.js';
import { singularityColor, formatIndex, glyphStride } from './field_view.js';
import { metricMeasures, heatmap, deviationHeatmap } from './views.js';
import { drawConvergence, timingRows } from './plots.js';
import { quadObj, uvObj, download, baseName } from './exports.js';
import { saveSession, loadSession, clearSession } from './persistence.js';
import { checkFetchUrl, intParam, fileNameOf } from './safe_url.js';
import { layerLegend } from './palette.js';
import { quadStatus } from './quad_status.js';

const kSymmetries = [1, 2, 4, 6];
const kTools = ['orbit', 'direction', 'frame', 'brush', 'curve'];
const kToolKeys = { o: 'orbit', d: 'direction', f: 'frame', b: 'brush', c: 'curve' };
// "Re-solve automatically when cheap, on demand when not": an edit re-solves by itself when the mesh has
// at most kAutoSolveMaxFaces faces and the last solve of this kind (with or without quads) took at most
// kCheapSolveSeconds in this page; otherwise the result is marked stale and the page asks for Solve.
const kAutoSolveMaxFaces = 30000;   // spot-sized meshes re-solve in well under a second
const kCheapSolveSeconds = 3;       // longer than this per edit and the page would lag behind the user
const kAutoSolveDelayMs = 250;
const kToolHelp = {
  orbit: 'Drag to orbit · right-drag to pan · wheel to zoom · click a constraint to select it · ? for help',
  direction: 'Press on a face and drag along the surface · a click selects',
  frame: 'Drag the first direction d₁; d₂ follows at the angle set below, lengths l₁, l₂',
  brush: 'Paint the faces that get size s; release to add the region',
  curve: 'Drag along the surface to sketch a curve the field follows',
};

export class App {
  constructor(doc = document, { storage = window.localStorage } = {}) {
    this.doc = doc;
    this.storage = storage;
    this.$ = (id) => doc.getElementById(id);
    this.viewer = new Viewer(this.$('viewport'));
    this.client = new SolverClient({
      // The worker crashed or ran out of memory while idle or busy: it is already replaced (with the
      // last mesh); the design lives here in the page and is untouched.
      onFault: (e) => this.showError(`${e.message}. The solver was restarted; your design is intact.`),
    });
    this.model = new DesignModel();
    this.mesh = null;         // {name, source, bytes, positions, indices, report, info}
    this.result = null;       // see solve()
    this.busy = null;         // null | 'loading' | 'solving' | 'exporting'
    this.error = null;
    this.message = '';
    this.progress = null;
    this.cancelRequested = false;
    this.tool = 'orbit';
    this.solveQuads = false;
    this.autoSolve = false;
    this.autoSolveTimer = null;
    this.cheapSolveSeconds = kCheapSolveSeconds;
    this.lastSolveSeconds = { plain: null, quads: null };   // wall time of the last solve in this page, per kind
    this.surfaceMode = 'plain';
    this.features = null;     // {angle, polylines} of the last geometry() call
    this.showFeatures = false;
    this.restoreOffer = null; // the autosaved session offered back, until restored or discarded
    this.selectedPoint = null; // {id, index}: a point of the selected curve (drag moves it, Delete removes it)
    this.autosaves = 0;
    this.autosaveError = null;
    this.loads = 0;
    this.solves = 0;
    this.exports = 0;

    this.tools = new SurfaceTools(this.viewer, {
      onDirection: (face, d) => this.addDirection(face, d),
      onStroke: (faces) => this.model.addScale(faces, this.numberOption('opt-scale', 2)),
      onCurve: (points) => this.model.addCurve(points, this.optionalNumber('opt-rate')),
      onClick: (face) => { const c = this.model.itemAtFace(face); this.selectedPoint = null; this.model.select(c ? c.id : null); },
      onMovePoint: (id, index, point) => { this.selectedPoint = { id, index }; this.model.moveCurvePoint(id, index, point); },
      onPointClick: (id, index) => {
        const same = this.selectedPoint && this.selectedPoint.id === id && this.selectedPoint.index === index;
        this.selectedPoint = same ? null : { id, index };
        this.drawConstraints();
        this.render();
      },
    });
    this.model.onChange(() => this.designChanged());
    this.bindUi();
    this.setTool('orbit');
  }

  // ---- start-up and loading ---------------------------------------------------------------------

  async start(search = window.location.search) {
    const params = new URLSearchParams(search);
    const N = intParam(params.get('N') ?? params.get('symmetry'), kSymmetries);
    if (N !== null) this.model.setParams({ symmetry: N });
    const tool = params.get('tool');
    if (kTools.includes(tool)) this.setTool(tool);
    const saved = loadSession(this.storage);
    if (saved) this.offerRestore(saved);
    const mesh = params.get('mesh') || kDefaultMesh;
    const entry = galleryEntry(mesh);
    if (entry) return this.loadGallery(entry);
    const checked = checkFetchUrl(mesh, 'the mesh URL parameter', window.location.href);
    if (checked.error) { this.showError(`Not loading the mesh: ${checked.error}.`); return false; }
    return this.loadUrl(checked.url.href, fileNameOf(checked.url), { kind: 'url', url: checked.url.href });
  }

  loadGallery(entry) { return this.loadUrl(entry.url, entry.file, { kind: 'gallery', name: entry.name }); }

  async loadUrl(url, name, source) {
    let bytes;
    this.setBusy('loading', `Loading ${name}…`);
    try {
      const response = await fetch(new URL(url, window.location.href));
      if (!response.ok) throw new Error(`HTTP ${response.status} ${response.statusText}`.trim());
      bytes = new Uint8Array(await response.arrayBuffer());
    } catch (e) {
      this.setBusy(null);
      this.showError(`Could not fetch ${name}: ${messageOf(e)}`);
      return false;
    }
    return this.loadBytes(bytes, name, source);
  }

  async loadFile(file) {
    this.setBusy('loading', `Reading ${file.name}…`);
    let bytes;
    try { bytes = new Uint8Array(await file.arrayBuffer()); } catch (e) {
      this.setBusy(null);
      this.showError(`Could not read ${file.name}: ${messageOf(e)}`);
      return false;
    }
    return this.loadBytes(bytes, file.name, { kind: 'file' });
  }

  // The previous mesh stays (drawn, and in the solver) unless the new one loads.
  async loadBytes(bytes, name, source = { kind: 'file' }) {
    this.setBusy('loading', `Loading ${name}…`);
    const previous = this.mesh;
    try {
      // loadTimes (test state): when the load began (performance.now()), ms in the worker (parse and
      // repair, plus the transfer), for the per-face info, and for building the drawn mesh.
      const t0 = performance.now();
      // The client transfers (detaches) what it is given: it gets a copy, `bytes` stays for restoring.
      const { positions, indices, report, build } = await this.client.loadMesh(bytes.slice(), name);
      this.solverBuild = build ?? null;   // 'threads' on a cross-origin-isolated page, else 'single'
      const t1 = performance.now();
      const info = computeMeshInfo(positions, indices);
      const t2 = performance.now();
      this.mesh = { name, source, bytes, positions, indices, report: report || {}, info };
      this.result = null;
      this.features = null;
      this.viewer.setMesh(positions, indices, info);
      this.loadTimes = { started_at: t0, worker_ms: t1 - t0, info_ms: t2 - t1, draw_ms: performance.now() - t2 };
      this.tools.radius = this.numberOption('opt-radius', 6) / 100 * info.bbox.diag;
      this.model.reset(info.faceCount);
      this.setBusy(null);
      this.showMessage(`Loaded ${name}.`);
      this.loads++;
      if (this.showFeatures) this.updateFeatures();
      this.render();
      return true;
    } catch (e) {
      if (previous) await this.restoreSolverMesh(previous);
      this.setBusy(null);
      const keep = previous ? ` Still showing ${previous.name}.` : '';
      this.showError(`Could not load ${name}: ${sentence(messageOf(e))}${keep}`);
      return false;
    }
  }

  async restoreSolverMesh(previous) {
    try { await this.client.loadMesh(previous.bytes.slice(), previous.name); } catch { /* shown on next solve */ }
  }

  // ---- the design -------------------------------------------------------------------------------

  design() { return this.model.toDesign(); }

  addDirection(face, d) {
    if (this.tool === 'frame') {
      const l1 = this.numberOption('opt-l1', 0.05), l2 = this.numberOption('opt-l2', 0.1);
      const angle = Math.max(5, Math.min(175, this.numberOption('opt-angle', 90)));
      this.model.addFrame(face, d, this.frameSecondDirection(face, d, angle), l1, l2);
    } else {
      const c = this.model.addDirection(face, d, this.optionalNumber('opt-length'));
      if (!c) this.showError('That face has a frame: it fixes the face’s metric, so a direction there would repeat or contradict it. Delete the frame first.');
    }
  }

  // d₂ = d₁ turned by `angleDeg` about face f's normal (a unit vector in the face plane).
  frameSecondDirection(face, d1, angleDeg) {
    const angle = angleDeg * Math.PI / 180;
    const n = [0, 1, 2].map((k) => this.mesh.info.normals[3 * face + k]);
    const b = cross(n, d1);
    const d2 = projectOntoFace(this.mesh.info, face, d1.map((x, k) => Math.cos(angle) * x + Math.sin(angle) * b[k]));
    const l = norm(d2);
    return d2.map((x) => x / l);
  }

  // The constraints drawn, with the handles of the selected curve's points (the tools grab those).
  drawConstraints() {
    const sp = this.selectedPoint;
    const curve = sp && this.model.items.find((c) => c.id === sp.id && c.kind === 'curve');
    if (sp && (sp.id !== this.model.selectedId || !curve || sp.index >= curve.points.length)) this.selectedPoint = null;
    const handles = this.viewer.setConstraints(this.model.items, this.model.selectedId, this.selectedPoint ? this.selectedPoint.index : -1);
    this.tools.setHandles(handles);
  }

  designChanged() {
    this.drawConstraints();
    this.markStale();
    this.autosave();
    if (this.autoSolve && this.mesh && (!this.result || this.result.stale)) {
      clearTimeout(this.autoSolveTimer);
      if (this.solveIsCheap()) this.autoSolveTimer = setTimeout(() => this.autoSolveNow(), kAutoSolveDelayMs);
      else this.showMessage(`Design changed. ${this.whyNotAuto()}: press Solve (Ctrl+Enter).`);
    }
  }

  // Cheap enough to re-solve after every edit (see kCheapSolveSeconds).
  solveIsCheap() {
    if (!this.mesh || this.mesh.info.faceCount > kAutoSolveMaxFaces) return false;
    const last = this.lastSolveSeconds[this.solveQuads ? 'quads' : 'plain'];
    return last === null || last <= this.cheapSolveSeconds;
  }

  whyNotAuto() {
    if (this.mesh && this.mesh.info.faceCount > kAutoSolveMaxFaces) return `Auto re-solve waits on meshes over ${kAutoSolveMaxFaces / 1000}k faces`;
    const last = this.lastSolveSeconds[this.solveQuads ? 'quads' : 'plain'];
    return `The last solve took ${last.toFixed(1)} s, too long to re-run on every edit`;
  }

  // Auto re-solve: now if idle, else once the running solve ends (solve() calls back here).
  autoSolveNow() {
    if (!this.autoSolve || !this.mesh || (this.result && !this.result.stale) || !this.solveIsCheap()) return;
    if (this.busy) { this.autoSolvePending = true; return; }
    this.solve();
  }

  designKey() { return JSON.stringify(this.design()); }

  markStale() {
    if (this.result && !this.result.stale && this.result.designKey !== this.designKey()) this.result.stale = true;
    this.render();
  }

  // ---- persistence ------------------------------------------------------------------------------

  autosave() {
    if (!this.mesh || this.restoreOffer) return;   // never overwrite a session still offered back
    this.autosaveError = saveSession(this.storage, { mesh: this.mesh, design: this.design(), views: { ...this.viewer.visibility } });
    if (!this.autosaveError) this.autosaves++;
  }

  offerRestore(saved) {
    this.restoreOffer = saved;
    const n = designItemCount(saved.design);
    const when = new Date(saved.savedAt);
    this.$('restore-text').textContent = `Restore the session of ${Number.isNaN(when.getTime()) ? 'earlier' : when.toLocaleString()}: ` +
      `${saved.mesh.name} with ${n} constraint${n === 1 ? '' : 's'}?`;
    this.$('restore-banner').hidden = false;
  }

  async restoreSession() {
    const saved = this.restoreOffer;
    if (!saved || this.busy) return false;
    this.dismissRestore();
    const src = saved.mesh.source || {};
    let ok = false;
    if (src.kind === 'gallery' && galleryEntry(src.name)) ok = await this.loadGallery(galleryEntry(src.name));
    else if (src.kind === 'url') {
      const c = checkFetchUrl(src.url, 'the saved mesh URL', window.location.href);
      ok = c.error ? (this.showError(`Cannot restore: ${c.error}.`), false) : await this.loadUrl(c.url.href, saved.mesh.name, { kind: 'url', url: c.url.href });
    } else if (saved.mesh.bytes) ok = await this.loadBytes(saved.mesh.bytes, saved.mesh.name, { kind: 'file' });
    else { this.showError(`Cannot restore: ${saved.mesh.name} was too large to keep in the browser; open it again, then load the design.`); }
    if (!ok) return false;
    try {
      this.model.loadDesign(saved.design);
      if (saved.views) this.setViews(saved.views);
      this.showMessage(`Restored the session: ${saved.mesh.name}, ${this.model.items.length} constraints.`);
      return true;
    } catch (e) {
      this.showError(`Could not restore the design: ${messageOf(e)}`);
      return false;
    }
  }

  dismissRestore(discard = false) {
    this.restoreOffer = null;
    this.$('restore-banner').hidden = true;
    if (discard) clearSession(this.storage);
    this.autosave();
  }

  saveDesign() {
    if (!this.mesh) return;
    const design = this.model.toDesign(`designed on ${this.mesh.name} in the metricframe web app`);
    download(this.doc, JSON.stringify(design, null, 2) + '\n', `${baseName(this.mesh.name)}-design.json`, 'application/json');
    this.exports++;
  }

  async loadDesignFile(file) {
    if (!this.mesh) return false;
    let json;
    try {
      json = JSON.parse(await file.text());
    } catch (e) {
      this.showError(`Could not read the design ${file.name}: not valid JSON (${messageOf(e)}).`);
      return false;
    }
    try {
      this.model.loadDesign(json);
      this.showMessage(`Loaded the design ${file.name}: ${this.model.items.length} constraints.`);
      return true;
    } catch (e) {
      this.showError(`Could not use the design ${file.name}: ${sentence(messageOf(e))} The current design is unchanged.`);
      return false;
    }
  }

  // ---- solving ----------------------------------------------------------------------------------

  async solve() {
    if (!this.mesh || this.busy) return;
    clearTimeout(this.autoSolveTimer);
    this.cancelRequested = false;
    this.setBusy('solving', 'Solving…');
    this.progress = { stage: 'start', fraction: 0, message: '' };
    this.render();
    const design = this.design();
    const designKey = JSON.stringify(design);
    const items = this.model.snapshotItems();
    const quads = this.solveQuads;
    const startedAt = performance.now();
    try {
      const answer = await this.client.solve(design, { quads, warm_start: true }, {
        onProgress: (stage, fraction, message) => {
          this.progress = { stage, fraction, message: message || '' };
          this.renderProgress();
        },
      });
      // The answer's work on the main thread, in separate tasks (each well under 50 ms on a 30k-face
      // mesh): read the result; build the field glyphs; the metric and quad layers; the surface
      // colours. drawTimes (ms per step) are in the test state.
      const times = {};
      let t = performance.now();
      const answerAt = t;
      const lap = (name) => { const now = performance.now(); times[name] = Math.round((now - t) * 10) / 10; t = now; };
      const report = answer.report || {};
      const field = fieldOf(answer, this.mesh.positions);
      const measures = answer.metricAxes ? metricMeasures(answer.metricAxes) : null;
      const result = {
        report, field, designKey, design, stale: false,
        summary: this.summarize(report, field, items),
        energyHistory: answer.energyHistory ? Array.from(answer.energyHistory) : [],
        timings: answer.timings || report.timings_s || {},
        metricAxes: answer.metricAxes || null,
        measures,
        deviations: {
          'size-error': answer.faceSizeDeviationPct?.length ? answer.faceSizeDeviationPct : null,
          'angle-error': answer.faceAngleDeviationDeg?.length ? answer.faceAngleDeviationDeg : null,
        },
        quads: answer.quadIndices && quads ? { positions: answer.quadPositions, indices: answer.quadIndices, patch: answer.quadPatch || null } : null,
        uv: answer.uv || null,
        uvMesh: answer.uvMesh || null,   // the refined mesh uv is on, when the solver refined the input
      };
      lap('read');
      await nextTask();
      t = performance.now();
      this.viewer.setField(field, answer.uvMesh || null);
      lap('field');
      await nextTask();
      t = performance.now();
      this.viewer.setSolveLayers({ metricAxes: answer.metricAxes, quadPositions: answer.quadPositions, quadIndices: answer.quadIndices,
        quadPatch: answer.quadPatch, uv: answer.uv, uvMesh: answer.uvMesh,
        quadIssues: quads ? quadIssueFaces(report.quads) : null });
      lap('layers');
      await nextTask();
      t = performance.now();
      this.result = result;
      this.applySurfaceMode();
      lap('surface');
      this.drawTimes = { ...times, answer_at: Math.round(answerAt), done_at: Math.round(performance.now()) };
      this.lastSolveSeconds[quads ? 'quads' : 'plain'] = (performance.now() - startedAt) / 1000;
      this.solves++;
      this.setBusy(null);
      const s = this.result.summary;
      const q = this.result.quads ? `, ${this.result.quads.indices.length / 4} quads` : '';
      const qs = this.result.quads ? quadStatus(report.quads, this.mesh.info.faceCount, design.parameters?.target_quads ?? null) : null;
      this.showMessage(`Solved: ${s.singularity_count} singularities, index sum ${fmt(s.index_sum)}${q}.${qs && qs.level !== 'ok' ? ` Quads: ${qs.title}.` : ''}`);
    } catch (e) {
      this.setBusy(null);
      if (this.cancelRequested) this.showMessage('Solve cancelled.');
      else this.showError(`Solve failed: ${messageOf(e)}`);
    } finally {
      this.progress = null;
      this.render();
      if (this.autoSolvePending) { this.autoSolvePending = false; setTimeout(() => this.autoSolveNow(), 0); }
    }
  }

  cancel() {
    if (this.busy !== 'solving') return;
    this.cancelRequested = true;
    this.client.cancel();
  }

  summarize(report, field, items) {
    const N = field.symmetry;
    const byIndex = {};
    for (const s of field.singularities) if (s.index !== 0) byIndex[s.index] = (byIndex[s.index] || 0) + 1;
    const alignment = items.filter((c) => c.kind === 'direction').map((c) => ({
      id: c.id, face: c.face,
      angle_deg: angleToNearestVector(this.mesh.info, c.face, c.direction, field.vectors, N),
    }));
    const angles = alignment.map((a) => a.angle_deg).filter((a) => a !== null);
    const reportField = (report && report.field) || {};
    return {
      symmetry: N,
      index_sum: reportField.index_sum ?? field.singularities.reduce((t, s) => t + s.index, 0) / N,
      index_sum_of_singularities: field.singularities.reduce((t, s) => t + s.index, 0) / N,
      singularity_count: field.singularities.filter((s) => s.index !== 0).length,
      singularities_by_index: byIndex,
      alignment,
      max_alignment_deg: angles.length ? Math.max(...angles) : null,
      timings_s: (report && report.timings_s) || {},
      glyph_stride: glyphStride(this.mesh.info.faceCount),
    };
  }

  // ---- exports ----------------------------------------------------------------------------------

  exportQuads() {
    const q = this.result && this.result.quads;
    if (!q) { this.showError('No quad mesh yet: turn on “Quads” and solve.'); return; }
    download(this.doc, quadObj(q.positions, q.indices, this.mesh.name, q.patch), `${baseName(this.mesh.name)}-quads.obj`);
    this.exports++;
  }

  exportUv() {
    const uv = this.result && this.result.uv;
    if (!uv) { this.showError('No parameterization yet: turn on “Quads” and solve.'); return; }
    // As the CLI's --out-uv: the mesh the map is on, the refined one when the solver refined the input.
    const on = this.result.uvMesh || this.mesh;
    download(this.doc, uvObj(on.positions, on.indices, uv, this.mesh.name), `${baseName(this.mesh.name)}-uv.obj`);
    this.exports++;
  }

  // The field file is written by the solver (fieldToJson): the solved design is solved once more with
  // field_json (warm-started, so the metric stage converges at once).
  async exportField() {
    if (!this.result || this.busy) { if (!this.result) this.showError('Nothing to export yet: solve first.'); return; }
    this.setBusy('exporting', 'Writing the field file…');
    try {
      const answer = await this.client.solve(this.result.design, { field_json: true, warm_start: true });
      download(this.doc, JSON.stringify(answer.field) + '\n', `${baseName(this.mesh.name)}-field.json`, 'application/json');
      this.exports++;
      this.setBusy(null);
      this.showMessage('Field file written.');
    } catch (e) {
      this.setBusy(null);
      this.showError(`Could not write the field file: ${messageOf(e)}`);
    }
  }

  // ---- views ------------------------------------------------------------------------------------

  setViews(patch) {
    const clean = {};
    for (const [k, v] of Object.entries(patch)) if (k in this.viewer.visibility && typeof v === 'boolean') clean[k] = v;
    this.viewer.setVisibility(clean);
    for (const el of this.doc.querySelectorAll('input[data-view]')) el.checked = !!this.viewer.visibility[el.dataset.view];
    this.autosave();
    this.render();
  }

  setSurfaceMode(mode) { this.surfaceMode = mode; this.applySurfaceMode(); this.render(); }

  applySurfaceMode() {
    const mode = this.surfaceMode;
    this.heatLegend = null;
    this.heatStats = null;
    if ((mode === 'size' || mode === 'anisotropy') && this.result?.measures) {
      const h = heatmap(mode, this.result.measures);
      this.viewer.setSurfaceMode('heatmap', h.colors);
      this.heatLegend = h.legend;
    } else if ((mode === 'size-error' || mode === 'angle-error') && this.result) {
      // Faces without a constraint of that kind (or no metric stage at all) are grey: NaN deviations.
      const values = this.result.deviations?.[mode] || new Float32Array(this.mesh.info.faceCount).fill(NaN);
      const h = deviationHeatmap(mode, values);
      this.viewer.setSurfaceMode('heatmap', h.colors);
      this.heatLegend = h.legend;
      this.heatStats = { mode, constrained_faces: h.constrained, max: h.max };
    } else if (mode === 'checker' && this.result?.uv) {
      this.viewer.setSurfaceMode('checker');
    } else {
      this.viewer.setSurfaceMode('plain');
    }
  }

  async updateFeatures() {
    if (!this.mesh) return;
    const angle = this.model.params.feature_angle_deg;
    try {
      const g = await this.client.geometry({ feature_angle_deg: angle });
      const P = this.mesh.positions;
      const polylines = g.curves.map((c) => {
        const pts = Array.from(c.vertices, (v) => [P[3 * v], P[3 * v + 1], P[3 * v + 2]]);
        if (c.closed && pts.length) pts.push(pts[0]);
        return pts;
      });
      this.features = { angle, count: g.curves.length, edges: g.feature.reduce((t, x) => t + x, 0) };
      this.viewer.setFeatures(polylines);
      this.viewer.setVisibility({ features: this.showFeatures });
    } catch (e) {
      this.showError(`Could not detect features: ${messageOf(e)}`);
    }
    this.render();
  }

  // ---- UI ---------------------------------------------------------------------------------------

  numberOption(id, fallback) { const v = Number(this.$(id).value); return Number.isFinite(v) && v > 0 ? v : fallback; }
  optionalNumber(id) { const t = this.$(id).value.trim(); if (!t) return null; const v = Number(t); return Number.isFinite(v) ? v : null; }

  bindUi() {
    const $ = this.$;
    const gallery = $('gallery');
    for (const e of kGallery) {
      const b = this.doc.createElement('button');
      b.type = 'button';
      b.textContent = e.name;
      b.title = e.title;
      b.dataset.mesh = e.name;
      b.addEventListener('click', () => { if (!this.busy) this.loadGallery(e); });
      gallery.appendChild(b);
    }
    $('open-file').addEventListener('click', () => $('file-input').click());
    $('file-input').addEventListener('change', (ev) => {
      const file = ev.target.files[0];
      ev.target.value = '';
      if (file && !this.busy) this.loadFile(file);
    });
    $('load-design').addEventListener('click', () => $('design-input').click());
    $('design-input').addEventListener('change', (ev) => {
      const file = ev.target.files[0];
      ev.target.value = '';
      if (file) this.loadDesignFile(file);
    });
    $('save-design').addEventListener('click', () => this.saveDesign());
    $('export-quads').addEventListener('click', () => this.exportQuads());
    $('export-uv').addEventListener('click', () => this.exportUv());
    $('export-field').addEventListener('click', () => this.exportField());
    $('wireframe').addEventListener('change', (ev) => this.viewer.setWireframe(ev.target.checked));
    $('reset-view').addEventListener('click', () => this.viewer.frame());
    $('help-button').addEventListener('click', () => this.toggleHelp(true));
    $('help-close').addEventListener('click', () => this.toggleHelp(false));
    $('restore-yes').addEventListener('click', () => this.restoreSession());
    $('restore-no').addEventListener('click', () => this.dismissRestore(true));
    for (const r of this.doc.querySelectorAll('input[name="tool"]')) {
      r.addEventListener('change', () => { if (r.checked) this.setTool(r.value); });
    }
    $('opt-radius').addEventListener('change', () => {
      if (this.mesh) this.tools.radius = this.numberOption('opt-radius', 6) / 100 * this.mesh.info.bbox.diag;
    });
    $('delete-constraint').addEventListener('click', () => this.deleteSelected());
    $('clear-constraints').addEventListener('click', () => this.model.clear());
    $('undo').addEventListener('click', () => this.model.undo());
    $('redo').addEventListener('click', () => this.model.redo());
    // Parameters: one undoable edit per change; out-of-range values are refused with the range.
    for (const key of ['lambda_star', 'omega_c', 'w_s', 'w_d', 'w_c', 'w_perp', 'w_a', 'target_quads']) {
      $(`p-${key}`).addEventListener('change', (ev) => this.editNumber('params', key, ev.target));
    }
    $('symmetry').addEventListener('change', (ev) => this.model.setParams({ symmetry: Number(ev.target.value) }));
    $('reset-params').addEventListener('click', () => this.model.setParams({ ...kDefaultParams, feature_angle_deg: this.model.params.feature_angle_deg }));
    for (const [id, key] of [['auto-curvature', 'curvature'], ['auto-features', 'features'], ['auto-boundary', 'boundary'], ['auto-sizing', 'feature_sizing']]) {
      $(id).addEventListener('change', (ev) => this.model.setAutos({ [key]: ev.target.checked }));
    }
    $('auto-epsilon').addEventListener('change', (ev) => this.editNumber('autos', 'epsilon_rel', ev.target));
    $('auto-smin').addEventListener('change', (ev) => this.editNumber('autos', 's_min', ev.target));
    $('auto-smax').addEventListener('change', (ev) => this.editNumber('autos', 's_max', ev.target));
    $('feature-angle').addEventListener('input', (ev) => { $('feature-angle-value').textContent = `${ev.target.value}°`; });
    $('feature-angle').addEventListener('change', (ev) => {
      this.model.setParams({ feature_angle_deg: Number(ev.target.value) });
      if (this.showFeatures) this.updateFeatures();
    });
    $('show-features').addEventListener('change', (ev) => {
      this.showFeatures = ev.target.checked;
      if (this.showFeatures && (!this.features || this.features.angle !== this.model.params.feature_angle_deg)) this.updateFeatures();
      else this.viewer.setVisibility({ features: this.showFeatures });
      this.render();
    });
    $('solve-quads').addEventListener('change', (ev) => { this.solveQuads = ev.target.checked; this.render(); });
    $('auto-solve').addEventListener('change', (ev) => { this.autoSolve = ev.target.checked; this.render(); if (this.autoSolve) this.autoSolveNow(); });
    $('solve').addEventListener('click', () => this.solve());
    $('cancel').addEventListener('click', () => this.cancel());
    for (const el of this.doc.querySelectorAll('input[data-view]')) {
      el.addEventListener('change', () => this.setViews({ [el.dataset.view]: el.checked }));
    }
    $('surface-mode').addEventListener('change', (ev) => this.setSurfaceMode(ev.target.value));
    this.doc.addEventListener('keydown', (ev) => this.keydown(ev));

    const viewport = $('viewport');
    const overlay = $('drop-overlay');
    let depth = 0;
    viewport.addEventListener('dragenter', (ev) => { ev.preventDefault(); depth++; overlay.hidden = false; });
    viewport.addEventListener('dragover', (ev) => { ev.preventDefault(); ev.dataTransfer.dropEffect = 'copy'; });
    viewport.addEventListener('dragleave', () => { if (--depth <= 0) { depth = 0; overlay.hidden = true; } });
    viewport.addEventListener('drop', (ev) => {
      ev.preventDefault();
      depth = 0; overlay.hidden = true;
      const file = ev.dataTransfer.files && ev.dataTransfer.files[0];
      if (file && !this.busy) this.loadFile(file);
    });
  }

  // A number field of the parameters or autos: empty clears an optional one; out of range is refused.
  editNumber(group, key, input) {
    const text = input.value.trim();
    const optional = (group === 'params' ? kDefaultParams : kDefaultAutos)[key] === null;
    let value = null;
    if (text) {
      value = Number(text);
      const [lo, hi, exLo, exHi] = kParamRanges[key];
      const ok = Number.isFinite(value) && (exLo ? value > lo : value >= lo) && (exHi ? value < hi : value <= hi)
        && (key !== 'target_quads' || Number.isInteger(value));
      if (!ok) {
        this.showError(`${key} must be ${key === 'target_quads' ? 'a whole number ' : 'a number '}in ${exLo ? '(' : '['}${lo}, ${hi}${exHi ? ')' : ']'}; kept ${this.model[group][key] ?? 'auto'}.`);
        this.renderParams();
        return;
      }
    } else if (!optional) { this.renderParams(); return; }
    if (group === 'autos' && ((key === 's_min' && value !== null && this.model.autos.s_max !== null && value > this.model.autos.s_max)
      || (key === 's_max' && value !== null && this.model.autos.s_min !== null && value < this.model.autos.s_min))) {
      this.showError('s_min must not exceed s_max.');
      this.renderParams();
      return;
    }
    if (group === 'params') this.model.setParams({ [key]: value }); else this.model.setAutos({ [key]: value });
  }

  keydown(ev) {
    const t = ev.target;
    const typing = t && (t.tagName === 'SELECT' || t.tagName === 'TEXTAREA'
      || (t.tagName === 'INPUT' && !['radio', 'checkbox', 'button', 'file', 'range'].includes(t.type)));
    if (typing) return;   // keys belong to the control being edited
    const mod = ev.ctrlKey || ev.metaKey;
    const key = ev.key.toLowerCase();
    if (mod && key === 'z') {
      ev.preventDefault();
      if (ev.shiftKey) this.model.redo(); else this.model.undo();
    } else if (mod && key === 'y') {
      ev.preventDefault();
      this.model.redo();
    } else if (mod && key === 's') {
      ev.preventDefault();
      this.saveDesign();
    } else if (mod && ev.key === 'Enter') {
      ev.preventDefault();
      this.solve();
    } else if (ev.key === 'Delete' || ev.key === 'Backspace') {
      if (this.model.selectedId !== null) { ev.preventDefault(); this.deleteSelected(); }
    } else if (ev.key === 'Escape') {
      if (!this.$('help').hidden) this.toggleHelp(false);
      else if (this.busy === 'solving') this.cancel();
      else { this.tools.abort(); this.selectedPoint = null; this.model.select(null); }
    } else if (ev.key === '?') {
      this.toggleHelp(this.$('help').hidden);
    } else if (!mod && !ev.altKey && kToolKeys[key]) {
      this.setTool(kToolKeys[key]);
    }
  }

  toggleHelp(show) { this.$('help').hidden = !show; if (show) this.$('help-close').focus(); }

  // Delete: the selected curve point if one is selected (a curve keeps ≥ 2 points), else the selected item.
  deleteSelected() {
    const sp = this.selectedPoint;
    if (sp && sp.id === this.model.selectedId) {
      const index = sp.index;
      this.selectedPoint = null;
      if (!this.model.removeCurvePoint(sp.id, index)) {
        this.selectedPoint = sp;
        this.showError('A curve needs at least 2 points: delete the whole curve instead (select it in the list, then Delete).');
      }
      return;
    }
    if (this.model.selectedId !== null) this.model.remove(this.model.selectedId);
  }

  setTool(tool) {
    this.tool = kTools.includes(tool) ? tool : 'orbit';
    this.tools.setMode(this.tool);
    this.$('viewport').dataset.tool = this.tool;
    for (const r of this.doc.querySelectorAll('input[name="tool"]')) r.checked = r.value === this.tool;
    for (const o of this.doc.querySelectorAll('.tool-options')) o.hidden = o.dataset.tool !== this.tool;
    this.render();
  }

  setBusy(what, message) {
    this.busy = what;
    if (message) this.showMessage(message);
    this.render();
  }

  showError(message) { this.error = message; this.message = ''; this.render(); }
  showMessage(message) { this.error = null; this.message = message; this.render(); }

  render() {
    const $ = this.$;
    const busy = !!this.busy;
    $('mesh-name').textContent = this.mesh ? this.mesh.name : '—';
    fillStats($('mesh-stats'), this.mesh ? meshStats(this.mesh) : []);
    this.renderConstraints();
    this.renderParams();
    $('save-design').disabled = !this.mesh;
    $('load-design').disabled = !this.mesh;
    $('export-quads').disabled = busy || !this.result?.quads;
    $('export-uv').disabled = busy || !this.result?.uv;
    $('export-field').disabled = busy || !this.result;
    $('solve').disabled = busy || !this.mesh;
    $('cancel').disabled = this.busy !== 'solving';
    $('open-file').disabled = busy;
    $('restore-yes').disabled = busy;
    for (const b of $('gallery').children) b.disabled = busy;
    this.renderProgress();
    // The result's readouts change only with the result (or its staleness): redrawn then, not on
    // every render (the plot's canvas reset and text cost ~10 ms each time).
    const readoutKey = this.result ? this.result : null;
    if (this.readoutsFor !== readoutKey || this.readoutsStale !== !!this.result?.stale) {
      this.readoutsFor = readoutKey;
      this.readoutsStale = !!this.result?.stale;
      fillStats($('result-stats'), this.result ? resultStats(this.result) : []);
      this.renderQuadStatus();
      fillStats($('timings'), this.result ? timingRows(this.result.timings) : []);
      $('solver-build').textContent = solverBuildText(this.solverBuild);
      this.convergencePoints = drawConvergence($('convergence'), this.result ? this.result.energyHistory : []).points;
    }
    this.renderLegend();
    this.renderHeatLegend();
    this.renderLayerLegend();
    $('auto-solve-note').textContent = this.autoSolve && this.mesh && !this.solveIsCheap() ? `${this.whyNotAuto()}: edits mark the result stale; press Solve.` : '';
    const status = $('status');
    status.textContent = this.error || this.message;
    status.className = `status ${this.error ? 'error' : 'info'}`;
    $('hint').textContent = kToolHelp[this.tool];
    $('tool-help').textContent = kToolHelp[this.tool];
  }

  renderConstraints() {
    const $ = this.$;
    const m = this.model;
    $('constraint-list').replaceChildren(...m.items.map((c, i) => {
      const li = this.doc.createElement('li');
      li.textContent = `#${i + 1}  ${describe(c)}`;
      li.dataset.id = String(c.id);
      li.dataset.kind = c.kind;
      li.classList.toggle('selected', c.id === m.selectedId);
      li.addEventListener('click', () => { this.selectedPoint = null; m.select(c.id === m.selectedId ? null : c.id); });
      return li;
    }));
    $('constraint-count').textContent = String(m.items.length);
    $('delete-constraint').disabled = m.selectedId === null;
    $('clear-constraints').disabled = m.items.length === 0;
    $('undo').disabled = !m.canUndo;
    $('redo').disabled = !m.canRedo;
    // The selected item's numbers, editable.
    const box = $('edit-selected');
    const sel = m.items.find((c) => c.id === m.selectedId);
    const fields = sel ? editableFields(sel) : [];
    box.hidden = !fields.length;
    box.replaceChildren(...fields.map(([key, label, optional]) => {
      const l = this.doc.createElement('label');
      l.className = 'row';
      l.append(`${label} `);
      const input = this.doc.createElement('input');
      input.type = 'number'; input.step = 'any'; input.id = `edit-${key}`;
      const current = key === 'angle' ? frameAngleDeg(sel) : sel[key];
      input.value = current ?? '';
      input.placeholder = optional ? 'none' : '';
      input.addEventListener('change', () => {
        const t = input.value.trim();
        const v = Number(t);
        if (key === 'angle') {
          if (Number.isFinite(v) && v >= 5 && v <= 175) { if (Math.abs(v - current) > 1e-6) m.updateItem(sel.id, { d2: this.frameSecondDirection(sel.face, sel.d1, v) }); }
          else { this.showError(`${label} must be a number in [5, 175].`); input.value = current; }
        } else if (!t && optional) m.updateItem(sel.id, { [key]: null });
        else if (Number.isFinite(v) && (key === 'rate' || v > 0)) m.updateItem(sel.id, { [key]: v });
        else { this.showError(`${label} must be ${key === 'rate' ? 'a number' : 'a positive number'}.`); input.value = current ?? ''; }
      });
      l.append(input);
      return l;
    }));
    if (sel && sel.kind === 'curve') {
      // Curve editing: drag a point's handle on the surface; click one to select it, then delete it.
      const sp = this.selectedPoint && this.selectedPoint.id === sel.id ? this.selectedPoint.index : null;
      const hint = this.doc.createElement('p');
      hint.className = 'hint-small';
      hint.textContent = sp === null ? `${sel.points.length} points: drag a handle to move it, click one to select it.`
        : `Point ${sp + 1} of ${sel.points.length} selected.`;
      const del = this.doc.createElement('button');
      del.type = 'button'; del.id = 'delete-point'; del.textContent = 'Delete point';
      del.disabled = sp === null;
      del.addEventListener('click', () => this.deleteSelected());
      box.append(hint, del);
    }
  }

  renderParams() {
    const $ = this.$;
    const p = this.model.params, a = this.model.autos;
    const set = (id, v) => { const el = $(id); if (this.doc.activeElement !== el) el.value = v === null || v === undefined ? '' : String(v); };
    for (const key of ['lambda_star', 'omega_c', 'w_s', 'w_d', 'w_c', 'w_perp', 'w_a', 'target_quads']) set(`p-${key}`, p[key]);
    $('symmetry').value = String(p.symmetry);
    $('feature-angle').value = String(p.feature_angle_deg);
    $('feature-angle-value').textContent = `${p.feature_angle_deg}°`;
    $('auto-curvature').checked = a.curvature;
    $('auto-features').checked = a.features;
    $('auto-boundary').checked = a.boundary;
    $('auto-sizing').checked = a.feature_sizing;
    set('auto-epsilon', a.epsilon_rel);
    set('auto-smin', a.s_min);
    set('auto-smax', a.s_max);
  }

  renderProgress() {
    const bar = this.$('progress');
    const text = this.$('progress-text');
    if (!this.progress) { bar.hidden = true; text.textContent = ''; return; }
    bar.hidden = false;
    bar.value = Math.max(0, Math.min(1, Number(this.progress.fraction) || 0));
    text.textContent = [this.progress.stage, this.progress.message].filter(Boolean).join(': ');
  }

  renderLegend() {
    const legend = this.$('legend');
    const field = this.result && this.result.field;
    if (!field || !this.result.summary.singularity_count || !this.viewer.visibility.singularities) { legend.hidden = true; return; }
    legend.hidden = false;
    const N = field.symmetry;
    const byIndex = this.result.summary.singularities_by_index;
    const keys = Object.keys(byIndex).map(Number).sort((a, b) => b - a);
    this.$('legend-items').replaceChildren(...keys.map((k) =>
      this.legendItem(singularityColor(k), `${formatIndex(k, N)}  × ${byIndex[k]}`, 'swatch')));
  }

  // The quads' state in words: a clean field-aligned grid, repaired, a fallback remesh, or holes left —
  // with what to try next (a finer density, as a button) when it is not the field's grid.
  renderQuadStatus() {
    const box = this.$('quad-status');
    const q = this.result && this.result.quads && this.result.report.quads;
    box.hidden = !q;
    this.quadStatus = null;
    if (!q) { box.replaceChildren(); return; }
    const st = quadStatus(q, this.mesh.info.faceCount, this.result.design.parameters?.target_quads ?? null);
    this.quadStatus = st;
    box.className = `quad-status ${st.level}`;
    box.dataset.level = st.level;
    const title = this.doc.createElement('div');
    title.className = 'quad-status-title';
    title.textContent = `Quads: ${st.title}`;
    const detail = this.doc.createElement('div');
    detail.textContent = st.detail;
    box.replaceChildren(title, detail);
    if (st.suggestQuads) {
      const b = this.doc.createElement('button');
      b.type = 'button'; b.id = 'quad-suggest';
      b.textContent = `Solve with Quads ≈ ${st.suggestQuads}`;
      b.title = 'Sets the quad density in Parameters and solves again';
      b.disabled = !!this.busy;
      b.addEventListener('click', () => { this.model.setParams({ target_quads: st.suggestQuads }); this.solveQuads = true; this.$('solve-quads').checked = true; this.solve(); });
      box.append(b);
    }
  }

  // The colours of the layers drawn (palette.js), for what is there and shown.
  renderLayerLegend() {
    const kinds = new Set();
    for (const c of this.model.items) kinds.add(c.kind === 'scale' ? (c.s >= 1 ? 'scaleUp' : 'scaleDown') : c.kind);
    const issues = this.viewer.quadIssueCounts;
    const r = this.result;
    const rows = layerLegend({
      kinds, selected: this.model.selectedId !== null, field: !!r, symmetry: r ? r.field.symmetry : 4,
      ellipses: !!r?.metricAxes, quads: !!r?.quads, features: !!(this.features && this.features.count && this.showFeatures),
      repaired: issues.repaired > 0, problems: issues.problems > 0, curveGaps: issues.curveGaps > 0,
    }, this.viewer.visibility);
    this.layerLegendRows = rows;
    const box = this.$('layer-legend');
    box.hidden = !rows.length;
    const key = JSON.stringify(rows);
    if (key === this.layerLegendKey) return;
    this.layerLegendKey = key;
    this.$('layer-legend-items').replaceChildren(...rows.map((row) => {
      const li = this.legendItem(row.color, row.label);
      li.dataset.layer = row.layer;
      li.dataset.color = row.color;
      return li;
    }));
  }

  // A legend row: a colour swatch (round for the singularity spheres, square for surfaces) and its label.
  legendItem(color, text, swatchClass = 'swatch square') {
    const li = this.doc.createElement('li');
    const sw = this.doc.createElement('span');
    sw.className = swatchClass;
    sw.style.background = color;
    const label = this.doc.createElement('span');
    label.textContent = text;
    li.append(sw, label);
    return li;
  }

  renderHeatLegend() {
    const box = this.$('heat-legend');
    const l = this.heatLegend;
    box.hidden = !l;
    if (!l) return;
    this.$('heat-legend-title').textContent = l.title;
    this.$('heat-legend-items').replaceChildren(...l.stops.map((s) => this.legendItem(s.color, s.label)));
  }

  // Plain data for tests (window.__metricframe.state) — a copy, never the live objects.
  snapshot() {
    const r = this.result;
    return {
      busy: this.busy,
      error: this.error,
      message: this.message,
      tool: this.tool,
      symmetry: this.model.params.symmetry,
      params: { ...this.model.params },
      autos: { ...this.model.autos },
      loads: this.loads,
      solves: this.solves,
      exports: this.exports,
      autosaves: this.autosaves,
      restoreOffered: !!this.restoreOffer,
      views: { ...this.viewer.visibility },
      surfaceMode: this.viewer.surfaceMode,
      colourMode: this.surfaceMode,
      heatLegend: this.heatLegend ? JSON.parse(JSON.stringify(this.heatLegend)) : null,
      heatStats: this.heatStats ? { ...this.heatStats } : null,
      features: this.features ? { ...this.features } : null,
      mesh: this.mesh ? {
        name: this.mesh.name, faces: this.mesh.info.faceCount, vertices: this.mesh.info.vertexCount,
        mean_edge: this.mesh.info.meanEdge, bbox_diagonal: this.mesh.info.bbox.diag,
        report: JSON.parse(JSON.stringify(this.mesh.report)),
      } : null,
      constraints: this.model.snapshotItems(),
      design: this.design(),
      selected: this.model.selectedId,
      selectedPoint: this.selectedPoint ? { ...this.selectedPoint } : null,
      canUndo: this.model.canUndo,
      canRedo: this.model.canRedo,
      progress: this.progress ? { ...this.progress } : null,
      result: r ? { ...JSON.parse(JSON.stringify(r.summary)), stale: r.stale,
        report: JSON.parse(JSON.stringify(r.report || {})),
        energy_history: r.energyHistory.slice(), timings: { ...r.timings },
        has_metric: !!r.metricAxes, quad_count: r.quads ? r.quads.indices.length / 4 : null,
        has_uv: !!r.uv, uv_faces: r.uv ? r.uv.length / 6 : null, uv_span: r.uv ? uvSpan(r.uv) : null, uv_on_refined_mesh: !!r.uvMesh, draw_ms: this.drawTimes ? { ...this.drawTimes } : null } : null,
      frames: this.viewer.frames,
      frameLog: this.viewer.frameLog.slice(-60),
      standInFaces: this.viewer.standInFaces,
      quadIssues: this.viewer.quadIssueCounts,
      glyphSamples: this.viewer.glyphSamples ? { ...this.viewer.glyphSamples } : null,
      quadStatus: this.quadStatus ? { ...this.quadStatus } : null,
      layerLegend: (this.layerLegendRows || []).map((x) => ({ ...x })),
      convergencePoints: this.convergencePoints ?? 0,
      lastSolveSeconds: { ...this.lastSolveSeconds },
      solverBuild: this.solverBuild ?? null,
      autoSolveCheap: this.solveIsCheap(),
      loadTimes: this.loadTimes ? { ...this.loadTimes } : null,
    };
  }
}

// ---- helpers ----------------------------------------------------------------------------------------

function describe(c) {
  const v = (d) => d.map((x) => x.toFixed(2)).join(', ');
  if (c.kind === 'direction') return `direction · face ${c.face} (${v(c.direction)})${c.length ? ` · length ${fmt(c.length)}` : ''}`;
  if (c.kind === 'frame') return `frame · face ${c.face} · l₁ ${fmt(c.l1)}, l₂ ${fmt(c.l2)}`;
  if (c.kind === 'scale') return `scale s = ${fmt(c.s)} · ${c.faces.length} faces`;
  if (c.kind === 'curve') return `curve · ${c.points.length} points · rate ${c.rate ?? 'κ'}`;
  return c.kind;
}

function frameAngleDeg(c) {
  const dot = c.d1.reduce((t, x, i) => t + x * c.d2[i], 0) / (Math.hypot(...c.d1) * Math.hypot(...c.d2));
  return Number((Math.acos(Math.max(-1, Math.min(1, dot))) * 180 / Math.PI).toFixed(3));
}

function editableFields(c) {
  if (c.kind === 'direction') return [['length', 'Length', true]];
  if (c.kind === 'frame') return [['l1', 'l₁', false], ['l2', 'l₂', false], ['angle', 'Angle d₁→d₂ (°)', false]];
  if (c.kind === 'scale') return [['s', 'Size s', false]];
  if (c.kind === 'curve') return [['rate', 'Rate r', true]];
  return [];
}

function designItemCount(d) {
  return ['directions', 'frames', 'scales', 'curves', 'angles'].reduce((t, k) => t + (Array.isArray(d[k]) ? d[k].length : 0), 0);
}

// The solve answer as {symmetry, vectors #F·N·3, singularities [{vertex, index (units 1/N), position}]}.
function fieldOf(answer, positions) {
  const N = answer.symmetry ?? answer.report?.field?.symmetry;
  const vectors = answer.vectors;
  if (!Number.isInteger(N) || N < 1 || !(vectors instanceof Float32Array)) {
    throw new Error('the solver returned no field (its report has no field stage)');
  }
  const sv = answer.singularityVertices || [];
  const si = answer.singularityIndices || [];
  const singularities = Array.from(sv, (v, i) => ({
    vertex: v, index: si[i], position: [positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]],
  }));
  return { symmetry: N, vectors, singularities };
}

const kMeshStatKeys = ['edges', 'boundary_loops', 'components', 'genus', 'euler_characteristic', 'format'];
function meshStats(mesh) {
  const m = (mesh.report && (mesh.report.mesh || mesh.report)) || {};
  const rows = [['faces', mesh.info.faceCount], ['vertices', mesh.info.vertexCount]];
  for (const k of kMeshStatKeys) {
    const v = m[k];
    if (typeof v === 'number' || typeof v === 'string' || typeof v === 'boolean') rows.push([k.replace(/_/g, ' '), fmt(v)]);
  }
  const repairs = mesh.report && mesh.report.repairs;
  const nRepairs = Array.isArray(repairs) ? repairs.length : (repairs && typeof repairs === 'object' ? Object.keys(repairs).length : 0);
  if (nRepairs) rows.push(['repairs', nRepairs]);
  rows.push(['mean edge', mesh.info.meanEdge.toPrecision(3)]);
  return rows;
}

function resultStats(result) {
  const s = result.summary;
  const rows = [
    ['symmetry', s.symmetry],
    ['singularities', s.singularity_count],
    ['index sum', fmt(s.index_sum)],
  ];
  if (s.max_alignment_deg !== null) rows.push(['max constraint angle', `${s.max_alignment_deg.toFixed(3)}°`]);
  const m = result.report.metric;
  if (m) {
    rows.push(['GN iterations', `${m.iterations}${m.converged ? '' : ' (not converged)'}`]);
    if (typeof m.size_deviation_pct === 'number') rows.push(['size deviation', `${m.size_deviation_pct.toFixed(2)} %`]);
    if (typeof m.angle_deviation_deg === 'number') rows.push(['angle deviation', `${m.angle_deviation_deg.toFixed(2)}°`]);
  }
  const q = result.report.quads;
  if (q) {
    rows.push(['quads', `${q.count}${q.pure_quad ? ', pure' : ', not pure'}${q.manifold ? ', manifold' : ', not manifold'}${q.closed ? ', closed' : ''}`]);
    if (typeof q.irregular_vertices === 'number') rows.push(['irregular vertices', q.irregular_vertices]);
    if (typeof q.min_scaled_jacobian === 'number') rows.push(['min scaled Jacobian', fmt(q.min_scaled_jacobian)]);
    const remeshed = (q.repairs || []).some((x) => x.kind === 'remeshed_component');
    if (q.repaired_regions) rows.push([remeshed ? 'remeshed / repaired (lime)' : 'repaired (lime)', `${q.repaired_regions} region${q.repaired_regions > 1 ? 's' : ''}, ${q.repaired_quads} quads`]);
    if (q.density_retries) rows.push(['finer grids tried', q.density_retries]);
    for (const p of q.problems || []) rows.push([`problem (charcoal): ${p.kind}`, sentence(p.message)]);
  }
  if (s.timings_s.total !== undefined) rows.push(['solve time', `${Number(s.timings_s.total).toFixed(2)} s`]);
  if (s.glyph_stride > 1) rows.push(['glyphs', `every ${s.glyph_stride}th face`]);
  if (result.stale) rows.push(['', 'design changed: solve again']);
  return rows;
}

// What the quad report names: the input faces under repair patches and where the output is still
// wrong, and the stretches of curve the quads do not follow (polylines, flat x, y, z).
function quadIssueFaces(q) {
  if (!q) return null;
  const faces = (list) => (Array.isArray(list) ? list.flatMap((p) => (Array.isArray(p.faces) ? p.faces : [])) : []);
  return { repaired: faces(q.repairs), problems: faces(q.problems), curveGaps: Array.isArray(q.curve_gap_polylines) ? q.curve_gap_polylines : [] };
}

function fillStats(dl, rows) {
  const doc = dl.ownerDocument;
  dl.replaceChildren(...rows.flatMap(([k, v]) => {
    const dt = doc.createElement('dt'); dt.textContent = k;
    const dd = doc.createElement('dd'); dd.textContent = String(v);
    return [dt, dd];
  }));
}

// Which wasm module the solver runs, beside the timings: the threaded one needs a cross-origin-isolated page.
function solverBuildText(build) {
  if (build === 'threads') return '(wasm, 2 threads)';
  if (build === 'single') return '(wasm, 1 thread: the page is not cross-origin isolated)';
  return '';
}
function fmt(x) { return typeof x === 'number' && !Number.isInteger(x) ? String(Number(x.toPrecision(4))) : String(x); }
// Yields to the event loop (a new task): the browser may paint and handle input in between.
function nextTask() { return new Promise((resolve) => { const c = new MessageChannel(); c.port1.onmessage = () => resolve(); c.port2.postMessage(null); }); }
function sentence(text) { return /[.!?]$/.test(text) ? text : `${text}.`; }
function messageOf(e) { return (e && e.message) || String(e); }

// The largest extent of a per-corner uv array over u and v: how many grid cells the map spans.
function uvSpan(uv) {
  let u0 = Infinity, u1 = -Infinity, v0 = Infinity, v1 = -Infinity;
  for (let i = 0; i + 1 < uv.length; i += 2) {
    u0 = Math.min(u0, uv[i]); u1 = Math.max(u1, uv[i]); v0 = Math.min(v0, uv[i + 1]); v1 = Math.max(v1, uv[i + 1]);
  }
  return uv.length ? Math.max(u1 - u0, v1 - v0) : 0;
}
