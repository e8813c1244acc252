// App: UI state of the design tool — which mesh (URL parameter, gallery, file picker, drag-and-drop),
// the direction constraints (with undo/redo), solve/cancel through the SolverClient (wasm in a Web
// Worker), and the readouts. Drawing is the Viewer's job; solving is the wasm module's.
import { SolverClient } from '@metricframe/solver-client';
import { Viewer } from './viewer.js';
import { DirectionTool } from './direction_tool.js';
import { ConstraintList } from './constraint_list.js';
import { computeMeshInfo, angleToNearestVector } from './mesh_info.js';
import { kGallery, kDefaultMesh, galleryEntry } from './gallery.js';
import { singularityColor, formatIndex, glyphStride } from './field_view.js';

const kSymmetries = [1, 2, 4, 6];

export class App {
  constructor(doc = document) {
    this.doc = doc;
    this.$ = (id) => doc.getElementById(id);
    this.viewer = new Viewer(this.$('viewport'));
    this.client = new SolverClient();
    this.constraints = new ConstraintList();
    this.mesh = null;         // {name, stats, info, faceCount}
    this.result = null;       // {report, field, summary, stale}
    this.busy = null;         // null | 'loading' | 'solving'
    this.error = null;        // last error message shown, or null
    this.message = '';
    this.progress = null;     // {stage, fraction, message} while solving
    this.cancelRequested = false;
    this.symmetry = 4;
    this.align = false;
    this.tool = 'orbit';
    this.loads = 0;           // completed mesh loads (tests wait on it)
    this.solves = 0;          // completed solves

    this.directionTool = new DirectionTool(this.viewer, {
      onDirection: (face, d) => this.constraints.add(face, d),
      onClick: (face) => {
        const c = this.constraints.items.find((x) => x.face === face);
        this.constraints.select(c ? c.id : null);
      },
    });
    this.constraints.onChange(() => this.constraintsChanged());
    this.bindUi();
  }

  // ---- start-up and loading ---------------------------------------------------------------------

  async start(search = window.location.search) {
    const params = new URLSearchParams(search);
    const N = Number(params.get('N') || params.get('symmetry'));
    if (kSymmetries.includes(N)) { this.symmetry = N; this.$('symmetry').value = String(N); }
    if (params.get('tool') === 'direction') this.setTool('direction');
    const mesh = params.get('mesh') || kDefaultMesh;
    const entry = galleryEntry(mesh);
    if (entry) await this.loadUrl(entry.url, entry.file);
    else await this.loadUrl(mesh, fileNameOf(mesh));
  }

  async loadUrl(url, name) {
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
    return this.loadBytes(bytes, name);
  }

  async loadFile(file) {
    this.setBusy('loading', `Reading ${file.name}…`);
    let bytes;
    try { bytes = new Uint8Array(await file.arrayBuffer()); } catch (e) {
      this.setBusy(null);
      this.showError(`Could not read ${file.name}: ${messageOf(e)}`);
      return false;
    }
    return this.loadBytes(bytes, file.name);
  }

  // The previous mesh stays (drawn, and in the solver) unless the new one loads.
  async loadBytes(bytes, name) {
    this.setBusy('loading', `Loading ${name}…`);
    const previous = this.mesh;
    try {
      // The client transfers (detaches) what it is given: it gets a copy, `bytes` stays for restoring.
      const { positions, indices, report } = await this.client.loadMesh(bytes.slice(), name);
      const info = computeMeshInfo(positions, indices);
      this.mesh = { name, bytes, positions, report: report || {}, info };
      this.result = null;
      this.constraints.reset();
      this.viewer.setMesh(positions, indices, info);
      this.setBusy(null);
      this.showMessage(`Loaded ${name}.`);
      this.loads++;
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

  // A failed load may have cost the solver its mesh (the worker may be re-created after an error):
  // hand it the previous mesh again, quietly.
  async restoreSolverMesh(previous) {
    try { await this.client.loadMesh(previous.bytes.slice(), previous.name); } catch { /* shown on next solve */ }
  }

  // ---- solving ----------------------------------------------------------------------------------

  design() {
    return {
      format: 'metricframe-design',
      version: 1,
      parameters: { symmetry: this.symmetry },
      auto: { features: this.align, boundary: this.align },
      directions: this.constraints.items.map((c) => ({ face: c.face, direction: c.direction.slice() })),
    };
  }

  // Downloads the design as a file (a local blob URL: no network).
  saveDesign() {
    if (!this.mesh) return;
    const design = { ...this.design(), description: `designed on ${this.mesh.name} in the metricframe web app` };
    const blob = new Blob([JSON.stringify(design, null, 2) + '\n'], { type: 'application/json' });
    const a = this.doc.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `${this.mesh.name.replace(/\.[^.]*$/, '')}-design.json`;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 0);
  }

  async solve() {
    if (!this.mesh || this.busy) return;
    this.cancelRequested = false;
    this.setBusy('solving', 'Solving…');
    this.progress = { stage: 'start', fraction: 0, message: '' };
    this.render();
    const design = this.design();
    const constraints = this.constraints.items.map((c) => ({ ...c, direction: c.direction.slice() }));
    try {
      const answer = await this.client.solve(design, {}, {
        onProgress: (stage, fraction, message) => {
          this.progress = { stage, fraction, message: message || '' };
          this.renderProgress();
        },
      });
      const report = answer.report || {};
      const field = fieldOf(answer, this.mesh.positions);
      this.result = { report, field, constraints, align: design.auto.features, summary: this.summarize(report, field, constraints), stale: false };
      this.viewer.setField(field);
      this.solves++;
      this.setBusy(null);
      const s = this.result.summary;
      this.showMessage(`Solved: ${s.singularity_count} singularities, index sum ${fmt(s.index_sum)}.`);
    } catch (e) {
      this.setBusy(null);
      if (this.cancelRequested) this.showMessage('Solve cancelled.');
      else this.showError(`Solve failed: ${messageOf(e)}`);
    } finally {
      this.progress = null;
      this.render();
    }
  }

  cancel() {
    if (this.busy !== 'solving') return;
    this.cancelRequested = true;
    this.client.cancel();
  }

  // Plain numbers for the readout and the test hook: index sum, singularity counts by index, and per
  // constrained face the angle between its constraint and the nearest of the field's N vectors.
  summarize(report, field, constraints) {
    const N = field.symmetry;
    const byIndex = {};
    for (const s of field.singularities) if (s.index !== 0) byIndex[s.index] = (byIndex[s.index] || 0) + 1;
    const alignment = constraints.map((c) => ({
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

  // ---- UI ---------------------------------------------------------------------------------------

  bindUi() {
    const $ = this.$;
    const gallery = $('gallery');
    for (const e of kGallery) {
      const b = this.doc.createElement('button');
      b.type = 'button';
      b.textContent = e.name;
      b.title = e.title;
      b.dataset.mesh = e.name;
      b.addEventListener('click', () => { if (!this.busy) this.loadUrl(e.url, e.file); });
      gallery.appendChild(b);
    }
    $('open-file').addEventListener('click', () => $('file-input').click());
    $('file-input').addEventListener('change', (ev) => {
      const file = ev.target.files[0];
      ev.target.value = '';
      if (file && !this.busy) this.loadFile(file);
    });
    $('wireframe').addEventListener('change', (ev) => this.viewer.setWireframe(ev.target.checked));
    $('reset-view').addEventListener('click', () => this.viewer.frame());
    for (const r of this.doc.querySelectorAll('input[name="tool"]')) {
      r.addEventListener('change', () => { if (r.checked) this.setTool(r.value); });
    }
    $('delete-constraint').addEventListener('click', () => this.deleteSelected());
    $('clear-constraints').addEventListener('click', () => this.constraints.clear());
    $('undo').addEventListener('click', () => this.constraints.undo());
    $('redo').addEventListener('click', () => this.constraints.redo());
    $('save-design').addEventListener('click', () => this.saveDesign());
    $('symmetry').addEventListener('change', (ev) => { this.symmetry = Number(ev.target.value); this.markStale(); });
    $('align-features').addEventListener('change', (ev) => { this.align = ev.target.checked; this.markStale(); });
    $('solve').addEventListener('click', () => this.solve());
    $('cancel').addEventListener('click', () => this.cancel());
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

  keydown(ev) {
    const t = ev.target;
    const typing = t && (t.tagName === 'SELECT' || t.tagName === 'TEXTAREA'
      || (t.tagName === 'INPUT' && !['radio', 'checkbox', 'button', 'file'].includes(t.type)));
    if (typing) return;   // keys belong to the control being edited
    const mod = ev.ctrlKey || ev.metaKey;
    if (mod && ev.key.toLowerCase() === 'z') {
      ev.preventDefault();
      if (ev.shiftKey) this.constraints.redo(); else this.constraints.undo();
    } else if (mod && ev.key.toLowerCase() === 'y') {
      ev.preventDefault();
      this.constraints.redo();
    } else if (ev.key === 'Delete' || ev.key === 'Backspace') {
      if (this.constraints.selectedId !== null) { ev.preventDefault(); this.deleteSelected(); }
    } else if (ev.key === 'Escape') {
      this.directionTool.abort();
      this.constraints.select(null);
    }
  }

  deleteSelected() {
    if (this.constraints.selectedId !== null) this.constraints.remove(this.constraints.selectedId);
  }

  setTool(tool) {
    this.tool = tool === 'direction' ? 'direction' : 'orbit';
    this.directionTool.setActive(this.tool === 'direction');
    this.$('viewport').classList.toggle('direction-tool', this.tool === 'direction');
    for (const r of this.doc.querySelectorAll('input[name="tool"]')) r.checked = r.value === this.tool;
    this.render();
  }

  constraintsChanged() {
    this.viewer.setConstraints(this.constraints.items, this.constraints.selectedId);
    this.markStale();
  }

  // The drawn field no longer answers the current design (it stays drawn until the next solve).
  markStale() {
    if (this.result && !this.result.stale) {
      const same = JSON.stringify(this.design().directions) === JSON.stringify(
        this.result.constraints.map((c) => ({ face: c.face, direction: c.direction })))
        && this.symmetry === this.result.summary.symmetry && this.align === this.result.align;
      if (!same) this.result.stale = true;
    }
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
    // Mesh
    $('mesh-name').textContent = this.mesh ? this.mesh.name : '—';
    fillStats($('mesh-stats'), this.mesh ? meshStats(this.mesh) : []);
    // Constraints
    const list = $('constraint-list');
    list.replaceChildren(...this.constraints.items.map((c, i) => {
      const li = this.doc.createElement('li');
      li.textContent = `#${i + 1}  face ${c.face}  (${c.direction.map((x) => x.toFixed(2)).join(', ')})`;
      li.dataset.id = String(c.id);
      li.classList.toggle('selected', c.id === this.constraints.selectedId);
      li.addEventListener('click', () => this.constraints.select(c.id === this.constraints.selectedId ? null : c.id));
      return li;
    }));
    $('constraint-count').textContent = String(this.constraints.items.length);
    $('delete-constraint').disabled = this.constraints.selectedId === null;
    $('clear-constraints').disabled = this.constraints.items.length === 0;
    $('save-design').disabled = !this.mesh;
    $('undo').disabled = !this.constraints.canUndo;
    $('redo').disabled = !this.constraints.canRedo;
    // Solve
    $('solve').disabled = busy || !this.mesh;
    $('cancel').disabled = this.busy !== 'solving';
    $('open-file').disabled = busy;
    for (const b of $('gallery').children) b.disabled = busy;
    this.renderProgress();
    fillStats($('result-stats'), this.result ? resultStats(this.result) : []);
    this.renderLegend();
    // Status
    const status = $('status');
    status.textContent = this.error || this.message;
    status.className = `status ${this.error ? 'error' : 'info'}`;
    $('hint').textContent = this.tool === 'direction'
      ? 'Drag on a face to set a direction · click an arrow’s face to select it'
      : 'Drag to orbit · right-drag to pan · wheel to zoom';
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
    if (!field || !this.result.summary.singularity_count) { legend.hidden = true; return; }
    legend.hidden = false;
    const N = field.symmetry;
    const byIndex = this.result.summary.singularities_by_index;
    const keys = Object.keys(byIndex).map(Number).sort((a, b) => b - a);
    this.$('legend-items').replaceChildren(...keys.map((k) => {
      const li = this.doc.createElement('li');
      const sw = this.doc.createElement('span');
      sw.className = 'swatch';
      sw.style.background = singularityColor(k);
      const label = this.doc.createElement('span');
      label.textContent = `${formatIndex(k, N)}  × ${byIndex[k]}`;
      li.append(sw, label);
      return li;
    }));
  }

  // Plain data for tests (window.__metricframe.state) — a copy, never the live objects.
  snapshot() {
    const r = this.result;
    return {
      busy: this.busy,
      error: this.error,
      message: this.message,
      tool: this.tool,
      symmetry: this.symmetry,
      align: this.align,
      loads: this.loads,
      solves: this.solves,
      mesh: this.mesh ? {
        name: this.mesh.name, faces: this.mesh.info.faceCount, vertices: this.mesh.info.vertexCount,
        mean_edge: this.mesh.info.meanEdge, bbox_diagonal: this.mesh.info.bbox.diag,
        report: JSON.parse(JSON.stringify(this.mesh.report)),
      } : null,
      constraints: this.constraints.items.map((c) => ({ id: c.id, face: c.face, direction: c.direction.slice() })),
      selected: this.constraints.selectedId,
      canUndo: this.constraints.canUndo,
      canRedo: this.constraints.canRedo,
      progress: this.progress ? { ...this.progress } : null,
      result: r ? { ...JSON.parse(JSON.stringify(r.summary)), stale: r.stale,
        report: JSON.parse(JSON.stringify(r.report || {})) } : null,
      frames: this.viewer.frames,
    };
  }
}

// The solve answer as {symmetry, vectors #F·N·3, singularities [{vertex, index (units 1/N), position}]}:
// the client returns flat typed arrays (singularityVertices, singularityIndices); positions come from
// the loaded mesh's vertices.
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

// The loader report's mesh facts worth a glance, in a fixed order (report keys: DESIGN.md).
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
  if (s.timings_s.total !== undefined) rows.push(['solve time', `${Number(s.timings_s.total).toFixed(2)} s`]);
  if (s.glyph_stride > 1) rows.push(['glyphs', `every ${s.glyph_stride}th face`]);
  if (result.stale) rows.push(['', 'design changed: solve again']);
  return rows;
}

function fillStats(dl, rows) {
  const doc = dl.ownerDocument;
  dl.replaceChildren(...rows.flatMap(([k, v]) => {
    const dt = doc.createElement('dt'); dt.textContent = k;
    const dd = doc.createElement('dd'); dd.textContent = String(v);
    return [dt, dd];
  }));
}

function fmt(x) { return typeof x === 'number' && !Number.isInteger(x) ? String(Number(x.toPrecision(4))) : String(x); }
function sentence(text) { return /[.!?]$/.test(text) ? text : `${text}.`; }
function messageOf(e) { return (e && e.message) || String(e); }
function fileNameOf(url) {
  try { return decodeURIComponent(new URL(url, window.location.href).pathname.split('/').pop()) || url; }
  catch { return String(url); }
}
