// <metricframe-viewer>: a frame field (or its metric, or its quads) of a mesh, embeddable in any page
// with one <script type="module" src=".../metricframe-viewer.js">. Each element has its own solver
// worker and WebGL canvas, so several viewers share a page without sharing state.
//
//   <metricframe-viewer mesh="meshes/spot.obj" design="designs/spot.json" view="field" readonly>
//
// Attributes (read when the element connects; changing mesh, design or view reloads):
//   mesh         URL of the mesh (.obj .off .ply .stl), http(s) or relative; or a gallery name (spot,
//                bob_small, cube). Required.
//   design       URL of a metricframe-design JSON (schema/design.schema.json); default: no constraints.
//   view         field (glyphs + singularities, default) | metric (unit ellipses + size heatmap) |
//                quads (the quad mesh alone).
//   interactive  adds a Direction tool: drag on the surface to add a direction; the field re-solves.
//   readonly     (the default) orbit and zoom only.
// Read-only state for tests and host pages: element.state {status, error, faces, view, singularities,
// index_sum, quads, directions}. Events: 'metricframe-solved', 'metricframe-error' (detail: message).
// No innerHTML: every user-given string reaches the page as textContent.
import { SolverClient } from '@metricframe/solver-client';
import { Viewer } from '../viewer.js';
import { SurfaceTools } from '../surface_tools.js';
import { computeMeshInfo } from '../mesh_info.js';
import { galleryEntry } from '../gallery.js';
import { metricMeasures, heatmap } from '../views.js';
import { checkFetchUrl, fileNameOf } from '../safe_url.js';

const kViews = ['field', 'metric', 'quads'];
const kMaxDesignBytes = 8 * 1024 * 1024;

const sheet = new CSSStyleSheet();
sheet.replaceSync(`
  :host { display: block; position: relative; height: 360px; border: 1px solid #d0d7de; border-radius: 6px;
    overflow: hidden; font: 12px/1.4 system-ui, sans-serif; color: #1f2328; background: #f3f4f6; }
  .view { position: absolute; inset: 0; }
  canvas { display: block; width: 100%; height: 100%; touch-action: none; }
  .status { position: absolute; left: 8px; bottom: 6px; background: rgba(255,255,255,.9); padding: 2px 6px; border-radius: 4px; }
  .status.error { background: #ffebe9; color: #82071e; }
  .bar { position: absolute; right: 6px; top: 6px; display: flex; gap: 4px; }
  button { font: inherit; padding: 2px 8px; border: 1px solid #d0d7de; border-radius: 4px; background: #f6f8fa; cursor: pointer; }
  button[aria-pressed="true"] { background: #ddf4ff; border-color: #54aeff; }
`);

export class MetricframeViewer extends HTMLElement {
  static get observedAttributes() { return ['mesh', 'design', 'view']; }

  #viewer = null;
  #client = null;
  #tools = null;
  #status = null;
  #mesh = null;
  #design = null;
  #generation = 0;
  #state = { status: 'idle', error: null, faces: 0, view: 'field', singularities: null, index_sum: null, quads: null, directions: 0, scales: 0 };

  get state() { return JSON.parse(JSON.stringify(this.#state)); }

  connectedCallback() {
    if (this.#viewer) return;
    const root = this.shadowRoot || this.attachShadow({ mode: 'open' });
    root.adoptedStyleSheets = [sheet];
    const view = document.createElement('div');
    view.className = 'view';
    this.#status = document.createElement('div');
    this.#status.className = 'status';
    root.append(view, this.#status);
    this.#viewer = new Viewer(view);
    this.#client = new SolverClient();
    if (this.hasAttribute('interactive') && !this.hasAttribute('readonly')) this.#addTools(root);
    this.#reload();
  }

  disconnectedCallback() {
    this.#generation++;
    this.#client?.dispose();
    this.#viewer?.dispose();
    this.#client = null; this.#viewer = null; this.#tools = null;
    this.shadowRoot?.replaceChildren();
  }

  attributeChangedCallback(name, oldValue, newValue) {
    if (this.#viewer && oldValue !== newValue) this.#reload();
  }

  #addTools(root) {
    const bar = document.createElement('div');
    bar.className = 'bar';
    const orbit = button('Orbit'), direction = button('Direction'), reset = button('Reset');
    const pick = (mode) => {
      this.#tools.setMode(mode);
      orbit.setAttribute('aria-pressed', String(mode === 'orbit'));
      direction.setAttribute('aria-pressed', String(mode === 'direction'));
    };
    orbit.addEventListener('click', () => pick('orbit'));
    direction.addEventListener('click', () => pick('direction'));
    reset.addEventListener('click', () => { if (this.#design) { this.#design.directions = this.#baseDirections.slice(); this.#solve(); } });
    bar.append(orbit, direction, reset);
    root.append(bar);
    this.#tools = new SurfaceTools(this.#viewer, {
      onDirection: (face, d) => {
        if (!this.#design) return;
        this.#design.directions = [...(this.#design.directions || []).filter((x) => x.face !== face), { face, direction: d }];
        this.#solve();
      },
      onStroke: () => {}, onCurve: () => {}, onClick: () => {},
    });
    pick('orbit');
  }

  #baseDirections = [];

  #show(text, error = false) {
    this.#status.textContent = text;
    this.#status.className = `status${error ? ' error' : ''}`;
    this.#state.status = error ? 'error' : text;
    this.#state.error = error ? text : null;
    if (error) this.dispatchEvent(new CustomEvent('metricframe-error', { detail: text }));
  }

  async #reload() {
    const gen = ++this.#generation;
    const view = this.getAttribute('view') || 'field';
    if (!kViews.includes(view)) return this.#show(`view="${view.slice(0, 40)}": use field, metric or quads`, true);
    this.#state.view = view;
    try {
      const meshAttr = this.getAttribute('mesh');
      if (!meshAttr) throw new Error('no mesh attribute');
      const entry = galleryEntry(meshAttr);
      let url, name;
      if (entry) { url = new URL(entry.url, document.baseURI); name = entry.file; } else {
        const c = checkFetchUrl(meshAttr, 'mesh', document.baseURI);
        if (c.error) throw new Error(c.error);
        url = c.url; name = fileNameOf(c.url);
      }
      this.#show(`Loading ${name}…`);
      const bytes = await fetchBytes(url, 'mesh');
      if (gen !== this.#generation) return;
      const { positions, indices } = await this.#client.loadMesh(bytes, name);
      if (gen !== this.#generation) return;
      const info = computeMeshInfo(positions, indices);
      this.#mesh = { positions, indices, info };
      this.#state.faces = info.faceCount;
      this.#viewer.setMesh(positions, indices, info);
      if (this.#tools) this.#tools.radius = 0.05 * info.bbox.diag;
      let design = { format: 'metricframe-design', version: 1 };
      const designAttr = this.getAttribute('design');
      if (designAttr) {
        const c = checkFetchUrl(designAttr, 'design', document.baseURI);
        if (c.error) throw new Error(c.error);
        const bytesD = await fetchBytes(c.url, 'design');
        if (bytesD.length > kMaxDesignBytes) throw new Error('design: larger than 8 MB');
        try { design = JSON.parse(new TextDecoder().decode(bytesD)); } catch (e) { throw new Error(`design: not valid JSON (${e.message})`); }
        if (!design || typeof design !== 'object' || Array.isArray(design)) throw new Error('design: must be a JSON object');
      }
      if (gen !== this.#generation) return;
      this.#design = design;
      this.#baseDirections = (design.directions || []).slice();
      await this.#solve(gen);
    } catch (e) {
      if (gen === this.#generation) this.#show(`Cannot show this viewer: ${e.message || e}`, true);
    }
  }

  async #solve(gen = this.#generation) {
    const view = this.#state.view;
    this.#show('Solving…');
    try {
      const r = await this.#client.solve(this.#design, { quads: view === 'quads', warm_start: true });
      if (gen !== this.#generation) return;
      const v = this.#viewer;
      const { positions } = this.#mesh;
      const sv = r.singularityVertices || [], si = r.singularityIndices || [];
      const singularities = Array.from(sv, (x, i) => ({ vertex: x, index: si[i], position: [positions[3 * x], positions[3 * x + 1], positions[3 * x + 2]] }));
      v.setField({ symmetry: r.symmetry, vectors: r.vectors, singularities });
      v.setSolveLayers({ metricAxes: r.metricAxes, quadPositions: r.quadPositions, quadIndices: r.quadIndices, uv: r.uv, uvMesh: r.uvMesh });
      v.setConstraints((this.#design.directions || []).map((d, i) => ({ id: i + 1, kind: 'direction', face: d.face, direction: d.direction })), null);
      if (view === 'metric') {
        v.setVisibility({ glyphs: false, ellipses: true, singularities: false });
        v.setSurfaceMode('heatmap', heatmap('size', metricMeasures(r.metricAxes)).colors);
      } else if (view === 'quads') {
        v.setVisibility({ glyphs: false, quadOnly: true, singularities: true });
      } else {
        v.setVisibility({ glyphs: true, singularities: true });
      }
      this.#state.singularities = singularities.filter((s) => s.index !== 0).length;
      this.#state.index_sum = r.report?.field?.index_sum ?? null;
      this.#state.quads = r.quadIndices ? r.quadIndices.length / 4 : null;
      this.#state.directions = (this.#design.directions || []).length;
      this.#state.scales = (this.#design.scales || []).length;
      const what = view === 'quads' ? `${this.#state.quads} quads` : `${this.#state.singularities} singularities`;
      this.#show(`${this.#state.faces} faces · ${what}`);
      this.#state.status = 'solved';
      this.dispatchEvent(new CustomEvent('metricframe-solved', { detail: this.state }));
    } catch (e) {
      if (gen === this.#generation) this.#show(`Solve failed: ${e.message || e}`, true);
    }
  }
}

function button(text) {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = text;
  return b;
}

async function fetchBytes(url, what) {
  let response;
  try { response = await fetch(url); } catch (e) { throw new Error(`${what}: could not fetch ${url.href} (${e.message})`); }
  if (!response.ok) throw new Error(`${what}: HTTP ${response.status} for ${url.href}`);
  return new Uint8Array(await response.arrayBuffer());
}

if (!customElements.get('metricframe-viewer')) customElements.define('metricframe-viewer', MetricframeViewer);
