// DesignModel: everything the user designs on one mesh — the primitives of Sec. 2.1 (directions with or
// without a length, full frames, isotropic scale regions, curves), the solver parameters and the
// automatic constraints — with undo/redo of every edit, and the translation to and from the design file
// v1 (schema/design.schema.json; core/design/parse_design.cpp is the reader and the judge).
//
// Plain data, immutable snapshots: an edit replaces `state` = {items, params, autos}, so undo/redo is a
// pair of stacks. Items:
//   {id, kind: 'direction', face, direction: [x,y,z], length?}        → directions[]
//   {id, kind: 'frame', face, d1, d2, l1, l2}                        → frames[]
//   {id, kind: 'scale', faces: [f...], s}                            → scales[]
//   {id, kind: 'curve', points: [{face, bary: [a,b,c]}...], rate?}   → curves[]
// Directions are unit 3D world vectors in the face plane (DESIGN.md). Bary weights follow the index
// buffer's corner order (= OpenMesh fv_range order, design.h).
//
// The model keeps designs valid by construction where the parser would refuse a conflict (schema/
// README.md rule 9): one direction per face (a new one replaces it), one frame per face and nothing
// else there (a frame replaces a direction on its face; a brush skips frame faces), and a newer scale
// region takes its faces from older regions with another size.

const kMaxHistory = 200;   // undo steps kept; snapshots share their unchanged items, so they are small

// The paper's defaults (Sec. 3.4; design.h), written out so the panel shows them.
export const kDefaultParams = Object.freeze({
  lambda_star: 0.95, omega_c: 0, w_s: 0.01, w_d: 0.01, w_c: 0.01, w_perp: 0, w_a: 1000, symmetry: 4,
  feature_angle_deg: 45, feature_min_length_rel: 0.05, target_quads: null,
});
export const kDefaultAutos = Object.freeze({
  curvature: false, features: false, boundary: false, feature_sizing: false,
  curvature_ratio_max: 5, curvature_ratio_min: 1.5, curvature_radius_rel: 0.02,
  epsilon_rel: 1e-4, s_min: null, s_max: null,
});

// Ranges the panel enforces (schema/design.schema.json); [min, max, exclusiveMin?, exclusiveMax?].
export const kParamRanges = {
  lambda_star: [0, 1], omega_c: [0, 100, false, true], w_s: [0, Infinity], w_d: [0, Infinity],
  w_c: [0, Infinity], w_perp: [0, Infinity], w_a: [0, Infinity], symmetry: [1, 12], feature_angle_deg: [0, 180, true, true],
  target_quads: [1, 1e9], epsilon_rel: [0, 1, true, true], s_min: [0, Infinity, true], s_max: [0, Infinity, true],
  feature_min_length_rel: [0, 1], curvature_ratio_max: [1, Infinity], curvature_ratio_min: [1, Infinity], curvature_radius_rel: [0, 1],
};

export class DesignModel {
  constructor() {
    this.faceCount = 0;
    this.state = emptyState();
    this.selectedId = null;
    this.undoStack = [];
    this.redoStack = [];
    this.nextId = 1;
    this.listeners = new Set();
  }

  get items() { return this.state.items; }
  get params() { return this.state.params; }
  get autos() { return this.state.autos; }
  get canUndo() { return this.undoStack.length > 0; }
  get canRedo() { return this.redoStack.length > 0; }

  onChange(fn) { this.listeners.add(fn); return () => this.listeners.delete(fn); }
  emit() { for (const fn of this.listeners) fn(this); }

  commit(next) {
    this.undoStack.push(this.state);
    if (this.undoStack.length > kMaxHistory) this.undoStack.shift();
    this.redoStack = [];
    this.state = next;
    this.dropStaleSelection();
    this.emit();
  }

  dropStaleSelection() { if (!this.state.items.some((c) => c.id === this.selectedId)) this.selectedId = null; }

  #commitItems(items, select = null) {
    this.commit({ ...this.state, items });
    if (select !== null) { this.selectedId = select; this.emit(); }
  }

  // ---- primitives -------------------------------------------------------------------------------

  addDirection(face, direction, length = null) {
    if (this.#frameOn(face)) return null;   // a frame fixes the face's metric: nothing else there (rule 9)
    const c = { id: this.nextId++, kind: 'direction', face, direction: direction.slice() };
    if (positive(length)) c.length = length;
    this.#commitItems([...this.items.filter((x) => !(x.kind === 'direction' && x.face === face)), c], c.id);
    return c;
  }

  addFrame(face, d1, d2, l1, l2) {
    const c = { id: this.nextId++, kind: 'frame', face, d1: d1.slice(), d2: d2.slice(), l1, l2 };
    const items = [];
    for (const x of this.items) {
      if ((x.kind === 'direction' || x.kind === 'frame') && x.face === face) continue;
      if (x.kind === 'scale' && x.faces.includes(face)) {
        const faces = x.faces.filter((f) => f !== face);
        if (faces.length) items.push({ ...x, faces });
        continue;
      }
      items.push(x);
    }
    this.#commitItems([...items, c], c.id);
    return c;
  }

  // A painted region: faces (unique), size s. Faces with a frame are skipped; older regions with a
  // different s lose these faces.
  addScale(faces, s) {
    const frames = new Set(this.items.filter((x) => x.kind === 'frame').map((x) => x.face));
    const own = [...new Set(faces)].filter((f) => !frames.has(f)).sort((a, b) => a - b);
    if (!own.length || !positive(s)) return null;
    const mine = new Set(own);
    const items = [];
    for (const x of this.items) {
      if (x.kind === 'scale' && x.s !== s) {
        const rest = x.faces.filter((f) => !mine.has(f));
        if (rest.length) items.push(rest.length === x.faces.length ? x : { ...x, faces: rest });
        continue;
      }
      items.push(x);
    }
    const c = { id: this.nextId++, kind: 'scale', faces: own, s };
    this.#commitItems([...items, c], c.id);
    return c;
  }

  // points: [{face, bary}] along the curve, consecutive duplicates already removed (≥ 2).
  addCurve(points, rate = null) {
    if (points.length < 2) return null;
    const c = { id: this.nextId++, kind: 'curve', points: points.map((p) => ({ face: p.face, bary: p.bary.slice() })) };
    if (Number.isFinite(rate)) c.rate = rate;
    this.#commitItems([...this.items, c], c.id);
    return c;
  }

  // Curve editing (one undoable edit each): point i of curve `id` moved to {face, bary} (a surface
  // point: the caller snapped it to the mesh), or removed. A curve keeps at least 2 points: removing
  // one of the last two is refused (false); delete the curve instead.
  moveCurvePoint(id, i, point) {
    const c = this.items.find((x) => x.id === id && x.kind === 'curve');
    if (!c || !(i >= 0 && i < c.points.length) || !point || !Number.isInteger(point.face)) return false;
    const points = c.points.map((p, j) => (j === i ? { face: point.face, bary: point.bary.slice() } : p));
    this.#commitItems(this.items.map((x) => (x === c ? { ...x, points } : x)));
    return true;
  }

  removeCurvePoint(id, i) {
    const c = this.items.find((x) => x.id === id && x.kind === 'curve');
    if (!c || !(i >= 0 && i < c.points.length) || c.points.length <= 2) return false;
    const points = c.points.filter((_, j) => j !== i);
    this.#commitItems(this.items.map((x) => (x === c ? { ...x, points } : x)));
    return true;
  }

  // Edits the numbers of one item (length, l1, l2, s, rate, d2); null removes an optional one. An edit
  // that changes nothing is no edit (a field's blur re-sends 'change'; undo must not stall on it).
  updateItem(id, patch) {
    const old = this.items.find((x) => x.id === id);
    if (!old || Object.entries(patch).every(([k, v]) => JSON.stringify(old[k] ?? null) === JSON.stringify(v ?? null))) return;
    const items = this.items.map((x) => {
      if (x.id !== id) return x;
      const y = { ...x };
      for (const [k, v] of Object.entries(patch)) { if (v === null || v === undefined) delete y[k]; else y[k] = v; }
      return y;
    });
    this.#commitItems(items);
  }

  remove(id) {
    if (!this.items.some((c) => c.id === id)) return;
    this.#commitItems(this.items.filter((c) => c.id !== id));
  }

  clear() { if (this.items.length) this.#commitItems([]); }

  #frameOn(face) { return this.items.some((x) => x.kind === 'frame' && x.face === face); }

  // The item drawn on a face: the last added wins (it is drawn on top).
  itemAtFace(face) {
    for (let i = this.items.length - 1; i >= 0; i--) {
      const x = this.items[i];
      if ((x.kind === 'direction' || x.kind === 'frame') && x.face === face) return x;
      if (x.kind === 'scale' && x.faces.includes(face)) return x;
      if (x.kind === 'curve' && x.points.some((p) => p.face === face)) return x;
    }
    return null;
  }

  select(id) {
    this.selectedId = this.items.some((c) => c.id === id) ? id : null;
    this.emit();
  }

  // ---- parameters and automatic constraints -----------------------------------------------------

  // An edit that changes nothing is no edit (a blur re-sends 'change'; undo must not stall on it).
  setParams(patch) { if (changes(this.params, patch)) this.commit({ ...this.state, params: { ...this.params, ...patch } }); }
  setAutos(patch) { if (changes(this.autos, patch)) this.commit({ ...this.state, autos: { ...this.autos, ...patch } }); }

  // ---- history ----------------------------------------------------------------------------------

  undo() {
    if (!this.undoStack.length) return false;
    this.redoStack.push(this.state);
    this.state = this.undoStack.pop();
    this.dropStaleSelection();
    this.emit();
    return true;
  }

  redo() {
    if (!this.redoStack.length) return false;
    this.undoStack.push(this.state);
    this.state = this.redoStack.pop();
    this.dropStaleSelection();
    this.emit();
    return true;
  }

  // A new mesh: primitives refer to its faces no more; parameters and autos stay (they are not per
  // face), except s_min / s_max, which are world lengths of the old mesh.
  reset(faceCount) {
    this.faceCount = faceCount;
    this.state = { ...this.state, items: [], autos: { ...this.state.autos, s_min: null, s_max: null } };
    this.selectedId = null; this.undoStack = []; this.redoStack = [];
    this.emit();
  }

  // ---- design file v1 ---------------------------------------------------------------------------

  toDesign(description) {
    const p = this.params, a = this.autos;
    const parameters = {
      lambda_star: p.lambda_star, omega_c: p.omega_c, w_s: p.w_s, w_d: p.w_d, w_c: p.w_c, w_perp: p.w_perp, w_a: p.w_a,
      symmetry: p.symmetry, feature_angle_deg: p.feature_angle_deg, feature_min_length_rel: p.feature_min_length_rel,
    };
    if (p.target_quads !== null) parameters.target_quads = p.target_quads;
    const auto = {
      curvature: a.curvature, features: a.features, boundary: a.boundary, feature_sizing: a.feature_sizing,
      curvature_ratio_max: a.curvature_ratio_max, curvature_ratio_min: a.curvature_ratio_min,
      curvature_radius_rel: a.curvature_radius_rel, epsilon_rel: a.epsilon_rel,
    };
    if (a.s_min !== null) auto.s_min = a.s_min;
    if (a.s_max !== null) auto.s_max = a.s_max;
    const d = { format: 'metricframe-design', version: 1 };
    if (description) d.description = description;
    d.parameters = parameters;
    d.auto = auto;
    const of = (kind) => this.items.filter((x) => x.kind === kind);
    const directions = of('direction').map((x) => withOptional({ face: x.face, direction: x.direction.slice() }, 'length', x.length));
    const frames = of('frame').map((x) => ({ face: x.face, d1: x.d1.slice(), d2: x.d2.slice(), l1: x.l1, l2: x.l2 }));
    const scales = of('scale').map((x) => ({ faces: x.faces.slice(), s: x.s }));
    const curves = of('curve').map((x) => {
      const c = withOptional({ points: x.points.map((q) => ({ face: q.face, bary: q.bary.slice() })) }, 'rate', x.rate);
      withOptional(c, 'length', x.length);
      if (x.cut_smoothness) c.cut_smoothness = true;
      return c;
    });
    if (scales.length) d.scales = scales;
    if (directions.length) d.directions = directions;
    if (frames.length) d.frames = frames;
    if (curves.length) d.curves = curves;
    return d;
  }

  // Replaces the design by a parsed design file (one undoable edit). Throws an Error naming the
  // first field that is wrong; the solver's parser checks the rest (conflicts, bary sums) on solve.
  loadDesign(json) {
    const next = designToState(json, this.faceCount, () => this.nextId++);
    this.commit(next);
  }

  // The state as plain data (autosave, tests).
  snapshotItems() { return JSON.parse(JSON.stringify(this.items)); }
}

function changes(current, patch) { return Object.entries(patch).some(([k, v]) => current[k] !== v); }
function emptyState() { return { items: [], params: { ...kDefaultParams }, autos: { ...kDefaultAutos } }; }
function positive(x) { return typeof x === 'number' && Number.isFinite(x) && x > 0; }
function withOptional(o, key, v) { if (v !== undefined && v !== null) o[key] = v; return o; }

// ---- reading a design file ----------------------------------------------------------------------

const kTopKeys = ['$schema', 'format', 'version', 'description', 'parameters', 'auto', 'scales', 'directions', 'angles', 'frames', 'curves'];

export function designToState(json, faceCount, newId) {
  const bad = (path, what) => { throw new Error(`design ${path}: ${what}`); };
  if (!json || typeof json !== 'object' || Array.isArray(json)) bad('', 'must be a JSON object');
  if (json.format !== 'metricframe-design') bad('format', 'must be "metricframe-design"');
  if (json.version !== 1) bad('version', `must be 1 (this app reads version 1), got ${JSON.stringify(json.version)}`);
  for (const k of Object.keys(json)) if (!kTopKeys.includes(k)) bad(k, 'unknown field');
  if (json.angles !== undefined && (!Array.isArray(json.angles) || json.angles.length)) {
    bad('angles', 'angle constraints are not editable in this app (use the CLI)');
  }
  const num = (v, path) => { if (typeof v !== 'number' || !Number.isFinite(v)) bad(path, 'must be a finite number'); return v; };
  const face = (v, path) => {
    if (!Number.isInteger(v) || v < 0 || v >= faceCount) bad(path, `must be a face id in [0, ${faceCount})`);
    return v;
  };
  const vec = (v, path) => {
    if (!Array.isArray(v) || v.length !== 3) bad(path, 'must be [x, y, z]');
    v.forEach((x, i) => num(x, `${path}[${i}]`));
    const l = Math.hypot(...v);
    if (!(l > 1e-12)) bad(path, 'must not be zero');
    return v.map((x) => x / l);
  };
  const arr = (v, path) => { if (v === undefined) return []; if (!Array.isArray(v)) bad(path, 'must be an array'); return v; };
  const obj = (v, path) => { if (v === undefined) return {}; if (!v || typeof v !== 'object' || Array.isArray(v)) bad(path, 'must be an object'); return v; };

  const params = { ...kDefaultParams };
  for (const [k, v] of Object.entries(obj(json.parameters, 'parameters'))) {
    if (!(k in kDefaultParams) && k !== 'quad_size') bad(`parameters.${k}`, 'unknown field');
    if (k === 'quad_size') bad('parameters.quad_size', 'not editable in this app; use target_quads');
    params[k] = num(v, `parameters.${k}`);
  }
  const autos = { ...kDefaultAutos };
  for (const [k, v] of Object.entries(obj(json.auto, 'auto'))) {
    if (!(k in kDefaultAutos)) bad(`auto.${k}`, 'unknown field');
    if (typeof kDefaultAutos[k] === 'boolean') {
      if (typeof v !== 'boolean') bad(`auto.${k}`, 'must be true or false');
      autos[k] = v;
    } else autos[k] = num(v, `auto.${k}`);
  }
  const items = [];
  arr(json.directions, 'directions').forEach((d, i) => {
    const p = `directions[${i}]`;
    const x = { id: newId(), kind: 'direction', face: face(d.face, `${p}.face`), direction: vec(d.direction, `${p}.direction`) };
    if (d.length !== undefined) x.length = num(d.length, `${p}.length`);
    items.push(x);
  });
  arr(json.frames, 'frames').forEach((d, i) => {
    const p = `frames[${i}]`;
    items.push({ id: newId(), kind: 'frame', face: face(d.face, `${p}.face`), d1: vec(d.d1, `${p}.d1`), d2: vec(d.d2, `${p}.d2`),
      l1: num(d.l1, `${p}.l1`), l2: num(d.l2, `${p}.l2`) });
  });
  arr(json.scales, 'scales').forEach((d, i) => {
    const p = `scales[${i}]`;
    const faces = arr(d.faces, `${p}.faces`).map((f, j) => face(f, `${p}.faces[${j}]`));
    if (!faces.length) bad(`${p}.faces`, 'must list at least one face');
    items.push({ id: newId(), kind: 'scale', faces, s: num(d.s, `${p}.s`) });
  });
  arr(json.curves, 'curves').forEach((d, i) => {
    const p = `curves[${i}]`;
    const points = arr(d.points, `${p}.points`).map((q, j) => {
      const b = q && q.bary;
      if (!Array.isArray(b) || b.length !== 3) bad(`${p}.points[${j}].bary`, 'must be [a, b, c]');
      b.forEach((x, k) => num(x, `${p}.points[${j}].bary[${k}]`));
      return { face: face(q.face, `${p}.points[${j}].face`), bary: b.slice() };
    });
    if (points.length < 2) bad(`${p}.points`, 'a curve needs at least 2 points');
    const x = { id: newId(), kind: 'curve', points };
    if (d.rate !== undefined) x.rate = num(d.rate, `${p}.rate`);
    if (d.length !== undefined) x.length = num(d.length, `${p}.length`);
    if (d.cut_smoothness !== undefined) x.cut_smoothness = d.cut_smoothness === true;
    items.push(x);
  });
  return { items, params, autos };
}
