// Viewer: the three.js scene of the design tool and of <metricframe-viewer> — camera framed from the
// bounding box, OrbitControls, render on demand, picking (Raycaster in NDC), and the drawables: the
// shaded mesh (flat normals; plain, heatmap or checkerboard), its wireframe, the user's primitives
// (arrows, frames, scale regions, curves), field glyphs, singularities, metric ellipses, the quad mesh
// (overlay or alone) and feature curves. Each layer can be shown or hidden (setVisibility).
// clear() disposes what it drew. Knows nothing of the UI or the solver: it is handed plain arrays.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { buildFieldGlyphs, buildSingularities, refinedGlyphSamples } from './field_view.js';
import { buildMetricEllipses, buildQuads, checkerTexture, buildPolylines, buildTube, buildFacePatch, buildQuadSubset, buildStreamlines } from './views.js';
import { pointAt } from './surface_tools.js';
import { kPalette, kPatchOpacity } from './palette.js';

// Colours: palette.js (one map for every layer, and the legend of them).
const kSurfaceColor = kPalette.surface;
const kWireColor = kPalette.wire;
const kArrowColor = kPalette.direction;
const kArrowSelectedColor = kPalette.selected;
const kPreviewColor = kPalette.preview;
const kScaleUpColor = kPalette.scaleUp;
const kScaleDownColor = kPalette.scaleDown;
const kCurveColor = kPalette.curve;
const kFeatureColor = kPalette.feature;
const kRepairedColor = kPalette.quadRepaired;
const kProblemColor = kPalette.quadProblem;
const kCurveGapColor = kPalette.quadCurveGap;

// Layers and whether they start visible.
export const kDefaultVisibility = Object.freeze({
  surface: true, constraints: true, glyphs: true, streamlines: false, singularities: true, ellipses: false,
  quads: false, quadOnly: false, features: false, quadIssues: true,
});
const kFov = 35;
const kProxyMinFaces = 100000;   // meshes this large orbit as a coarse stand-in…
const kProxyLevels = [30000, 10000, 3000];   // …of about this many faces, coarser while frames are slow
const kOrbitFrameBudgetMs = 66;  // a stand-in whose frames come slower than this (under 15 fps) steps coarser
const kOrbitFramesMeasured = 4;  // frame intervals measured before such a step

export class Viewer {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.canvas = this.renderer.domElement;
    this.canvas.className = 'viewer-canvas';
    container.appendChild(this.canvas);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf3f4f6);
    this.camera = new THREE.PerspectiveCamera(kFov, 1, 0.01, 100);
    this.scene.add(this.camera);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a99, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(0.5, 0.8, 1);            // a headlight from above-left of the eye, moves with the camera
    this.camera.add(key);

    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false;      // on-demand rendering: no animation loop to damp in
    this.controls.addEventListener('change', () => this.requestRender());
    // Big meshes orbit as a coarse stand-in (vertex clustering, ~kProxyFaces faces; the field, metric
    // and quad layers hidden) and are drawn in full again when the drag ends: a software rasterizer
    // such as SwiftShader, or a weak GPU, cannot redraw 268k faces at an interactive rate.
    this.controls.addEventListener('start', () => this.setMoving(true));
    this.controls.addEventListener('end', () => this.setMoving(false));
    this.meshGroup = new THREE.Group();
    this.constraintGroup = new THREE.Group();
    this.fieldGroup = new THREE.Group();
    this.singularityGroup = new THREE.Group();
    this.ellipseGroup = new THREE.Group();
    this.quadLineGroup = new THREE.Group();
    this.quadSolidGroup = new THREE.Group();
    this.featureGroup = new THREE.Group();
    this.quadIssueGroup = new THREE.Group();
    this.streamlineGroup = new THREE.Group();
    this.previewGroup = new THREE.Group();
    this.field = null;
    this.groups = [this.meshGroup, this.constraintGroup, this.fieldGroup, this.streamlineGroup, this.singularityGroup, this.ellipseGroup,
      this.quadLineGroup, this.quadSolidGroup, this.featureGroup, this.quadIssueGroup, this.previewGroup];
    this.scene.add(...this.groups);
    this.visibility = { ...kDefaultVisibility };
    this.surfaceMode = 'plain';        // 'plain' | 'heatmap' | 'checker'
    this.checker = null;

    this.surface = null;
    this.wireframe = null;
    this.info = null;
    this.wireframeVisible = false;
    this.raycaster = new THREE.Raycaster();
    this.renderPending = false;
    this.frames = 0;
    this.frameLog = [];
    this.proxyLevel = 0;             // index into kProxyLevels; kept across meshes (it measures the machine)
    this.orbitIntervals = [];

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  // Orbiting a big mesh: the stand-in instead of the surface and the per-face layers.
  setMoving(moving) {
    if (!this.info || this.info.faceCount < kProxyMinFaces || !this.surface) return;
    if (moving) this.buildProxy();
    this.moving = moving;
    this.movingSince = performance.now();
    this.orbitIntervals = [];
    this.applyVisibility();
  }

  // The stand-in at the current level. The finest one is clustered from the mesh (O(#V + #F), about
  // 0.1 s on igea: built while idle after the first frame, so the first drag does not wait for it);
  // the coarser ones from the finest, which takes milliseconds.
  buildProxy() {
    if (!this.info || this.info.faceCount < kProxyMinFaces) return;
    if (!this.proxyFinest) this.proxyFinest = clusterDecimate(this.positions, this.indices, this.info.bbox, kProxyLevels[0]);
    const faces = kProxyLevels[this.proxyLevel];
    if (this.proxy && this.proxy.userData.faces === faces) return;
    const geometry = this.proxyLevel === 0 ? this.proxyFinest
      : clusterDecimate(this.proxyFinest.attributes.position.array, this.proxyFinest.index.array, this.info.bbox, faces);
    if (this.proxy) {
      if (this.proxy.geometry !== this.proxyFinest) this.proxy.geometry.dispose();
      this.meshGroup.remove(this.proxy);
    }
    this.proxy = new THREE.Mesh(geometry, this.plainMaterial);
    this.proxy.userData.faces = faces;
    this.proxy.visible = !!this.moving;
    this.meshGroup.add(this.proxy);
  }

  // While orbiting: when the stand-in's frames come slower than the budget, the next coarser one.
  // Frame times here are the renderer's (GPU or software rasterizer) as the page sees them.
  measureOrbitFrame(now, previous) {
    if (!this.moving || !this.proxy || previous < this.movingSince) return;
    this.orbitIntervals.push(now - previous);
    if (this.orbitIntervals.length < kOrbitFramesMeasured) return;
    const sorted = this.orbitIntervals.slice(-kOrbitFramesMeasured).sort((a, b) => a - b);
    const median = sorted[sorted.length >> 1];
    if (median > kOrbitFrameBudgetMs && this.proxyLevel + 1 < kProxyLevels.length) {
      this.proxyLevel++;
      this.orbitIntervals = [];
      this.buildProxy();
      this.applyVisibility();
    }
  }

  // What the quad repairs / problems layer draws (for the tests): repaired counts the patch quads when
  // the solver said which quads are patches (quadPatch), else the input faces under them; problems
  // counts input faces, curveGaps the stretches of curve drawn.
  get quadIssueCounts() {
    const count = (color) => this.quadIssueGroup.children.filter((m) => m.material.color.getHex() === color)
      .reduce((n, m) => n + m.geometry.attributes.position.count / (m.name === 'quad-patches' ? 6 : 3), 0);
    return { repaired: count(kRepairedColor), problems: count(kProblemColor),
      curveGaps: this.quadIssueGroup.children.filter((m) => m.name === 'curve-gap').length,
      repairedAs: this.repairsAsQuads ? 'quads' : 'faces' };
  }

  // The stand-in's face count now, or 0 (for the tests' reports).
  get standInFaces() {
    return this.proxy ? this.proxy.geometry.index.count / 3 : 0;
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  // Shader programs of every kind of layer, compiled once while the page is idle after the first mesh
  // is drawn, so that the frames after a solve (glyphs, singularities, ellipses, quads, heatmaps) reuse
  // them: creating a program stalls the main thread for 100+ ms on SwiftShader, which has no
  // KHR_parallel_shader_compile. The warm-up objects (one face each) stay alive.
  prewarm() {
    if (this.warmObjects) return;
    // The real builders on a one-face stand-in, so materials and attributes (hence program keys) match.
    const one = { faceCount: 1, vertexCount: 3, centroids: new Float32Array(3), normals: new Float32Array([0, 0, 1]),
      edgeLength: new Float32Array([1]), faceSize: new Float32Array([1]), meanEdge: 1, bbox: { min: [0, 0, 0], max: [1, 1, 1], diag: 1 } };
    const face = (withColor, withUv) => {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), 3));
      g.setAttribute('normal', new THREE.BufferAttribute(new Float32Array([0, 0, 1, 0, 0, 1, 0, 0, 1]), 3));
      if (withColor) g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(9), 3));
      if (withUv) g.setAttribute('uv', new THREE.BufferAttribute(new Float32Array(6), 2));
      return g;
    };
    const surface = { roughness: 0.9, metalness: 0, flatShading: true, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 };
    this.checker ??= checkerTexture();
    const quads = buildQuads(new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]), new Uint32Array([0, 1, 2, 3]), 0);
    const builders = [
      () => new THREE.Mesh(face(true, false), new THREE.MeshStandardMaterial({ ...surface, vertexColors: true })),   // heatmaps
      () => new THREE.Mesh(face(true, true), new THREE.MeshStandardMaterial({ ...surface, map: this.checker })),     // checkerboard
      () => buildFieldGlyphs(one, new Float32Array(12), 4),
      () => buildSingularities(one, [{ vertex: 0, index: 1, position: [0, 0, 0] }], 4),
      () => buildMetricEllipses(one, new Float32Array([1, 0, 0, 0, 0.5, 0])),
      () => quads.lines,
      () => quads.solid,
      () => buildFacePatch(new Float32Array(9), new Uint32Array([0, 1, 2]), one.normals, [0], 0, 0xffffff, 0.4),
      () => buildTube([[0, 0, 0], [1, 0, 0]], 0.1, 0xffffff),
    ];
    this.warmObjects = [];
    // The per-face builders' loops also run once on a few thousand synthetic faces, in their own
    // tasks while idle: V8 then has them optimized before the first solve's layers are built (a
    // first, interpreted run of the ellipse loop took ~35 of the ~40 ms of a 500-face mesh's layers).
    const many = syntheticFaces(2000);
    setTimeout(() => { if (this.warmObjects) disposeObject(buildMetricEllipses(many, many.axes)); }, 0);
    setTimeout(() => { if (this.warmObjects) disposeObject(buildFieldGlyphs(many, many.vectors, 4)); }, 0);
    // One program per task: creating a program blocks the main thread (~100 ms on SwiftShader).
    builders.forEach((build) => setTimeout(() => {
      if (!this.warmObjects) return;   // disposed meanwhile
      const o = build();
      const materials = this.renderer.compile(o, this.camera, this.scene);
      // Its first use reads the link status, which waits for the GPU process to finish compiling:
      // do that now, in this task, not in the first frame after a solve.
      for (const m of materials) this.renderer.properties.get(m).currentProgram?.getUniforms();
      this.warmObjects.push(o);        // kept: three frees a program when its last material is disposed
    }, 0));
  }

  // New layers compile their shaders off the main thread first (KHR_parallel_shader_compile through
  // compileAsync; a synchronous compile inside render() blocks the page for 100+ ms on SwiftShader).
  // Until they are ready, frames keep showing the previous layers.
  compileThenRender() {
    const token = {};
    this.compileToken = token;
    this.renderer.compileAsync(this.scene, this.camera).then(() => {
      if (this.compileToken !== token) return;
      this.compileToken = null;
      this.requestRender();
    });
  }

  requestRender() {
    if (this.renderPending || this.compileToken) return;
    this.renderPending = true;
    requestAnimationFrame((now) => {
      this.renderPending = false;
      const t0 = performance.now();
      this.renderer.render(this.scene, this.camera);
      const last = this.frameLog[this.frameLog.length - 1];
      if (last) this.measureOrbitFrame(now, last.at);
      this.frames++;
      // The last frames (for the performance tests): when each was drawn and what render() cost.
      this.frameLog.push({ at: now, render_ms: performance.now() - t0 });
      if (this.frameLog.length > 240) this.frameLog.splice(0, this.frameLog.length - 240);
      // After the first frame of a mesh: the other layers' shaders, while the page is idle.
      if (this.info && !this.warmScheduled) { this.warmScheduled = true; setTimeout(() => this.prewarm(), 0); }
      if (this.info && !this.proxyFinest && !this.proxyScheduled) {
        this.proxyScheduled = true;
        setTimeout(() => { this.proxyScheduled = false; this.buildProxy(); }, 0);
      }
    });
  }

  // positions #V·3, indices #F·3; info from computeMeshInfo. Replaces everything drawn before.
  setMesh(positions, indices, info) {
    this.clear();
    this.info = info;
    this.positions = positions;
    this.indices = indices;
    // The plain surface is the indexed mesh (#V vertices: a sixth of the vertex work and upload of a
    // per-corner copy); flatShading takes each face's normal from screen-space derivatives. Triangle i
    // is face i (the raycaster's faceIndex). Per-face colours and per-corner uv need a per-corner copy,
    // built when first needed (flatGeometry).
    const indexed = new THREE.BufferGeometry();
    indexed.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    indexed.setIndex(new THREE.BufferAttribute(indices, 1));
    this.indexedGeometry = indexed;
    this.flatGeom = null;
    const material = new THREE.MeshStandardMaterial({
      color: kSurfaceColor, roughness: 0.85, metalness: 0, flatShading: true, side: THREE.DoubleSide,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,   // lines drawn on it stay visible
    });
    this.surface = new THREE.Mesh(indexed, material);
    this.plainMaterial = material;
    this.meshGroup.add(this.surface);
    if (this.wireframeVisible) this.buildWireframe();
    this.applyVisibility();
    this.frame();
    this.requestRender();
  }

  // Camera looks at the bounding box centre, far enough that the bounding sphere fits the narrower
  // field of view.
  frame() {
    if (!this.info) return;
    const { min, max, diag } = this.info.bbox;
    const center = new THREE.Vector3((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2);
    const radius = Math.max(diag / 2, 1e-9);
    const vfov = THREE.MathUtils.degToRad(kFov);
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * this.camera.aspect);
    // 0.95: a bounding sphere is loose around most shapes, tight around a cube; both still fit.
    const dist = radius / Math.sin(Math.min(vfov, hfov) / 2) * 0.95;
    // Three-quarter view from slightly above (y up), looking across the longer horizontal extent.
    const dir = (max[2] - min[2] > max[0] - min[0] ? new THREE.Vector3(1, 0.35, -0.5)
      : new THREE.Vector3(0.5, 0.35, 1)).normalize();
    this.camera.position.copy(center).addScaledVector(dir, dist);
    this.camera.near = dist / 100;
    this.camera.far = dist * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
    this.requestRender();
  }

  setWireframe(visible) {
    this.wireframeVisible = visible;
    if (visible && !this.wireframe && this.surface) this.buildWireframe();
    if (this.wireframe) this.wireframe.visible = visible;
    this.compileThenRender();
  }

  // The wireframe is built when first shown: each edge once, as an index pair. Typed arrays only — a 268k-face mesh takes ~50 ms here,
  // THREE.WireframeGeometry seconds.
  buildWireframe() {
    const idx = this.indices, F = idx.length / 3;
    const seen = new Set();
    const seg = new Uint32Array(6 * F);
    let n = 0;
    for (let f = 0; f < F; f++) {
      for (let e = 0; e < 3; e++) {
        const a = idx[3 * f + e], b = idx[3 * f + (e + 1) % 3];
        const key = a < b ? a * 4294967296 + b : b * 4294967296 + a;
        if (seen.has(key)) continue;
        seen.add(key);
        seg[n++] = a; seg[n++] = b;
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(this.positions, 3));
    g.setIndex(new THREE.BufferAttribute(seg.slice(0, n), 1));
    this.wireframe = new THREE.LineSegments(g, new THREE.LineBasicMaterial({
      color: kWireColor, transparent: true, opacity: 0.18, depthWrite: false,
    }));
    this.meshGroup.add(this.wireframe);
  }

  // items: DesignModel items (direction, frame, scale, curve); the selected one in another colour. A
  // selected curve also shows its points as handles (selectedPoint: the index of the selected one).
  // Returns the handles {id, points} of the selected curve (world positions), or null.
  setConstraints(items, selectedId, selectedPoint = -1) {
    let handles = null;
    disposeChildren(this.constraintGroup);
    if (!this.info) return;
    const info = this.info;
    for (const c of items) {
      const selected = c.id === selectedId;
      const color = selected ? kArrowSelectedColor : kArrowColor;
      const first = this.constraintGroup.children.length;
      if (c.kind === 'direction') {
        this.constraintGroup.add(this.makeArrow(c.face, c.direction, color, c.length ? 1.15 : 1));
      } else if (c.kind === 'frame') {
        const m = Math.max(c.l1, c.l2);
        this.constraintGroup.add(this.makeArrow(c.face, c.d1, color, 1.3 * c.l1 / m));
        this.constraintGroup.add(this.makeArrow(c.face, c.d2, selected ? kArrowSelectedColor : kPalette.frameSecond, 1.3 * c.l2 / m));
      } else if (c.kind === 'scale') {
        const col = selected ? kArrowSelectedColor : (c.s >= 1 ? kScaleUpColor : kScaleDownColor);
        this.constraintGroup.add(buildFacePatch(this.positions, this.indices, info.normals, c.faces, 0.04 * info.meanEdge, col, selected ? kPatchOpacity.selected : kPatchOpacity.scale));
      } else if (c.kind === 'curve') {
        const pts = c.points.map((p) => this.surfacePoint(p.face, p.bary, 0.15 * info.meanEdge));
        const radius = Math.min(0.12 * info.meanEdge, 0.004 * info.bbox.diag);
        const tube = buildTube(pts, radius, selected ? kArrowSelectedColor : kCurveColor);
        if (tube) this.constraintGroup.add(tube);
        if (selected) {
          handles = { id: c.id, points: pts };
          this.constraintGroup.add(buildHandles(pts, 2.6 * radius, selectedPoint));
        }
      }
      for (const o of this.constraintGroup.children.slice(first)) Object.assign(o.userData, { constraintId: c.id, kind: c.kind, selected });
    }
    this.requestRender();
    return handles;
  }

  // What the constraint layer draws, for the tests: one entry per drawn constraint {id, kind, selected,
  // colors (hex of its materials)}.
  constraintDrawables() {
    const byId = new Map();
    for (const o of this.constraintGroup.children) {
      const { constraintId, kind, selected } = o.userData;
      if (constraintId === undefined) continue;
      if (!byId.has(constraintId)) byId.set(constraintId, { id: constraintId, kind, selected, colors: new Set() });
      o.traverse((x) => { if (x.material && x.name !== 'curve-handles') byId.get(constraintId).colors.add(x.material.color.getHex()); });
    }
    return [...byId.values()].map((d) => ({ ...d, colors: [...d.colors] }));
  }

  // Client position (CSS pixels) of a world point.
  worldToScreen(p) {
    const c = new THREE.Vector3(p[0], p[1], p[2]).project(this.camera);
    const r = this.canvas.getBoundingClientRect();
    return { x: r.left + (c.x + 1) / 2 * r.width, y: r.top + (1 - c.y) / 2 * r.height };
  }

  // A point of face f at barycentric weights, lifted along the face normal.
  surfacePoint(f, bary, lift) {
    const p = pointAt(this.positions, this.indices, f, bary);
    return [0, 1, 2].map((k) => p[k] + lift * this.info.normals[3 * f + k]);
  }

  // What a tool is drawing (null to hide): {kind: 'arrow', face, direction} | {kind: 'faces', faces}
  // | {kind: 'polyline', points}.
  setPreview(p) {
    disposeChildren(this.previewGroup);
    if (p && this.info) {
      if (p.kind === 'arrow' && p.face !== null && p.direction) this.previewGroup.add(this.makeArrow(p.face, p.direction, kPreviewColor));
      if (p.kind === 'faces' && p.faces.length) this.previewGroup.add(buildFacePatch(this.positions, this.indices, this.info.normals, p.faces, 0.05 * this.info.meanEdge, kPreviewColor, 0.4));
      if (p.kind === 'polyline' && p.points.length >= 2) this.previewGroup.add(buildPolylines([p.points], kPreviewColor, 'curve-preview'));
    }
    this.requestRender();
  }

  // ---- solve layers ---------------------------------------------------------------------------

  // {metricAxes?, quadPositions?, quadIndices?, uv?, uvMesh?} from a solve; absent parts clear their layer.
  // uv is per corner of the input's faces, or of uvMesh's {positions, indices, parentFace} when the
  // solver refined the input for the parameterization (the checker is then drawn on that mesh).
  // quadIssues: {repaired, problems: face ids of the input mesh, curveGaps: polylines (flat x, y, z)}, from report.quads;
  // quadPatch (Int32Array #Q: the repair a quad's patch belongs to, −1 for the field's grid): when
  // given, the repair layer draws those quads themselves rather than the input faces under them (on a
  // CAD mesh those are long slivers, far larger than the patches).
  setSolveLayers({ metricAxes, quadPositions, quadIndices, quadPatch, uv, uvMesh, quadIssues } = {}) {
    for (const g of [this.ellipseGroup, this.quadLineGroup, this.quadSolidGroup, this.quadIssueGroup]) disposeChildren(g);
    if (this.surfaceMode === 'checker' && this.uvMesh) this.setSurfaceMode('plain');
    if (this.uvGeom) { this.uvGeom.dispose(); this.uvGeom = null; }
    const validUvMesh = uvMesh && uvMesh.indices && uvMesh.positions && uvMesh.parentFace
      && uvMesh.parentFace.length === uvMesh.indices.length / 3 && uv && uv.length === 2 * uvMesh.indices.length;
    this.uvMesh = validUvMesh ? uvMesh : null;
    this.uv = uv && (validUvMesh || !uvMesh) ? uv : null;
    this.repairsAsQuads = false;
    if (!this.info) return;
    if (metricAxes && metricAxes.length === 6 * this.info.faceCount) this.ellipseGroup.add(buildMetricEllipses(this.info, metricAxes));
    if (quadPositions && quadIndices && quadIndices.length) {
      const { lines, solid, plainLines } = buildQuads(quadPositions, quadIndices, 0.25 * this.info.meanEdge);
      this.quadLineGroup.add(lines);
      this.quadSolidGroup.add(solid, plainLines);
    }
    if (quadIssues) {
      const F = this.info.faceCount, lift = 0.06 * this.info.meanEdge;
      const valid = (faces) => (faces || []).filter((f) => Number.isInteger(f) && f >= 0 && f < F);
      const repaired = valid(quadIssues.repaired), problems = valid(quadIssues.problems);
      const patchQuads = !!(quadPositions && quadIndices && quadPatch && quadPatch.length === quadIndices.length / 4);
      this.repairsAsQuads = patchQuads;
      if (patchQuads) {
        const patch = buildQuadSubset(quadPositions, quadIndices, (q) => quadPatch[q] >= 0, lift, kRepairedColor, kPatchOpacity.quadRepaired);
        if (patch) this.quadIssueGroup.add(patch);
      } else if (repaired.length) {
        this.quadIssueGroup.add(buildFacePatch(this.positions, this.indices, this.info.normals, repaired, lift, kRepairedColor, kPatchOpacity.quadRepaired));
      }
      if (problems.length) this.quadIssueGroup.add(buildFacePatch(this.positions, this.indices, this.info.normals, problems, 1.5 * lift, kProblemColor, kPatchOpacity.quadProblem));
      // Curve stretches off the quad edges: tubes along the curve (the faces beside it can be CAD
      // slivers across the whole part), a little thicker than a sketched curve's.
      const radius = Math.min(0.2 * this.info.meanEdge, 0.006 * this.info.bbox.diag);
      for (const flat of quadIssues.curveGaps || []) {
        const pts = [];
        for (let i = 0; i + 2 < flat.length; i += 3) pts.push([flat[i], flat[i + 1], flat[i + 2]]);
        const tube = buildTube(pts, radius, kCurveGapColor);
        if (tube) { tube.name = 'curve-gap'; this.quadIssueGroup.add(tube); }
      }
    }
    if (this.surfaceMode === 'checker' && !this.uv) this.setSurfaceMode('plain');
    this.applyVisibility();
  }

  // Feature / boundary curves: polylines of [x,y,z].
  setFeatures(polylines) {
    disposeChildren(this.featureGroup);
    if (polylines && polylines.length) this.featureGroup.add(buildPolylines(polylines, kFeatureColor, 'features'));
    this.applyVisibility();
  }

  // 'plain', 'heatmap' (colors: Float32Array #F·3, one colour per face) or 'checker' (the solve's uv).
  // The per-corner copy of the surface: triangle i is face i, each corner with its face's normal.
  // Typed arrays only: a 268k-face mesh takes a few ms (three's toNonIndexed + computeVertexNormals
  // ~10× that).
  flatGeometry() {
    if (this.flatGeom) return this.flatGeom;
    const positions = this.positions, indices = this.indices, n = this.info.normals;
    const F = indices.length / 3;
    const flatPos = new Float32Array(9 * F), flatNormal = new Float32Array(9 * F);
    for (let f = 0; f < F; f++) {
      for (let k = 0; k < 3; k++) {
        const v = 3 * indices[3 * f + k], o = 9 * f + 3 * k;
        flatPos[o] = positions[v]; flatPos[o + 1] = positions[v + 1]; flatPos[o + 2] = positions[v + 2];
        flatNormal[o] = n[3 * f]; flatNormal[o + 1] = n[3 * f + 1]; flatNormal[o + 2] = n[3 * f + 2];
      }
    }
    const flat = new THREE.BufferGeometry();
    flat.setAttribute('position', new THREE.BufferAttribute(flatPos, 3));
    flat.setAttribute('normal', new THREE.BufferAttribute(flatNormal, 3));
    this.flatGeom = flat;
    return flat;
  }

  // The checker's surface when the map lives on a refinement of the input (uvMesh): its own per-corner
  // copy with per-face normals, built once per solve.
  uvGeometry() {
    if (this.uvGeom) return this.uvGeom;
    const { positions, indices } = this.uvMesh;
    const F = indices.length / 3;
    const flatPos = new Float32Array(9 * F), flatNormal = new Float32Array(9 * F);
    const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
    for (let f = 0; f < F; f++) {
      for (let k = 0; k < 3; k++) {
        const v = 3 * indices[3 * f + k], o = 9 * f + 3 * k;
        flatPos[o] = positions[v]; flatPos[o + 1] = positions[v + 1]; flatPos[o + 2] = positions[v + 2];
      }
      a.fromArray(flatPos, 9 * f); b.fromArray(flatPos, 9 * f + 3).sub(a); c.fromArray(flatPos, 9 * f + 6).sub(a);
      b.cross(c).normalize();
      for (let k = 0; k < 3; k++) b.toArray(flatNormal, 9 * f + 3 * k);
    }
    const flat = new THREE.BufferGeometry();
    flat.setAttribute('position', new THREE.BufferAttribute(flatPos, 3));
    flat.setAttribute('normal', new THREE.BufferAttribute(flatNormal, 3));
    this.uvGeom = flat;
    return flat;
  }

  setSurfaceMode(mode, colors = null) {
    if (!this.surface) return false;
    const F = this.info.faceCount;
    const uvFaces = this.uvMesh ? this.uvMesh.indices.length / 3 : F;   // the faces uv is on
    if (this.surface.material !== this.plainMaterial) this.surface.material.dispose();
    this.surface.material = this.plainMaterial;
    this.surface.geometry = this.indexedGeometry;
    this.surfaceMode = 'plain';
    const checker = mode === 'checker' && this.uv && this.uv.length === 6 * uvFaces;
    const geom = checker && this.uvMesh ? this.uvGeometry()
      : (mode === 'heatmap' && colors && colors.length === 3 * F) || checker ? this.flatGeometry() : this.indexedGeometry;
    this.surface.geometry = geom;
    if (mode === 'heatmap' && colors && colors.length === 3 * F) {
      const c = new Float32Array(9 * F);
      for (let f = 0; f < F; f++) {
        const r = colors[3 * f], g = colors[3 * f + 1], bl = colors[3 * f + 2];
        for (let k = 0; k < 3; k++) { c[9 * f + 3 * k] = r; c[9 * f + 3 * k + 1] = g; c[9 * f + 3 * k + 2] = bl; }
      }
      geom.setAttribute('color', new THREE.BufferAttribute(c, 3));
      this.surface.material = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.9, metalness: 0, flatShading: true,
        side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
      this.surfaceMode = 'heatmap';
    } else if (checker) {
      // One grid unit = one checker square: the 2×2 texture repeats every 2 units.
      const uv = new Float32Array(6 * uvFaces);
      for (let i = 0; i < 6 * uvFaces; i++) uv[i] = this.uv[i] / 2;
      geom.setAttribute('uv', new THREE.BufferAttribute(uv, 2));
      this.checker ??= checkerTexture();
      this.surface.material = new THREE.MeshStandardMaterial({ map: this.checker, roughness: 0.9, metalness: 0, flatShading: true,
        side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
      this.surfaceMode = 'checker';
    }
    this.compileThenRender();
    return this.surfaceMode === mode;
  }

  setVisibility(patch) { Object.assign(this.visibility, patch); this.applyVisibility(); }

  applyVisibility() {
    const v = this.visibility;
    const quadOnly = v.quadOnly && this.quadSolidGroup.children.length > 0;
    this.meshGroup.visible = v.surface && !quadOnly;
    this.constraintGroup.visible = v.constraints && !quadOnly;
    this.fieldGroup.visible = v.glyphs && !quadOnly;
    // Streamlines are traced when first shown (tracing costs time on big meshes).
    if (v.streamlines && this.field && this.info && !this.streamlineGroup.children.length) {
      this.streamlineGroup.add(buildStreamlines(this.positions, this.indices, this.info, this.field.vectors, this.field.symmetry));
    }
    this.streamlineGroup.visible = v.streamlines && !quadOnly;
    this.singularityGroup.visible = v.singularities;
    this.ellipseGroup.visible = v.ellipses && !quadOnly;
    this.quadLineGroup.visible = v.quads && !quadOnly;
    this.quadSolidGroup.visible = quadOnly;
    this.featureGroup.visible = v.features;
    this.quadIssueGroup.visible = v.quadIssues;
    if (this.proxy) {
      const moving = !!this.moving;
      this.proxy.visible = moving && this.meshGroup.visible;
      if (this.surface) this.surface.visible = !moving;
      if (this.wireframe) this.wireframe.visible = this.wireframeVisible && !moving;
      if (moving) for (const g of [this.fieldGroup, this.streamlineGroup, this.ellipseGroup, this.quadLineGroup]) g.visible = false;
    }
    this.compileThenRender();
  }

  // A solid arrow (shaft + head) lying on face f along `direction`, a few faces long: lines are 1 px
  // in WebGL, too thin to see among the field glyphs.
  makeArrow(face, direction, color, relLength = 1) {
    const info = this.info;
    const n = new THREE.Vector3().fromArray(info.normals, 3 * face);
    const h = info.edgeLength[face];
    const length = relLength * Math.min(4 * Math.max(h, info.meanEdge), 0.08 * info.bbox.diag);   // a few faces, at most 8% of the size
    const origin = new THREE.Vector3().fromArray(info.centroids, 3 * face).addScaledVector(n, 0.1 * length);
    const d = new THREE.Vector3().fromArray(direction).normalize();
    const material = new THREE.MeshStandardMaterial({ color, roughness: 0.6, metalness: 0 });
    const shaftLength = 0.72 * length, headLength = length - shaftLength;
    const shaft = new THREE.Mesh(new THREE.CylinderGeometry(0.045 * length, 0.045 * length, shaftLength, 10), material);
    shaft.position.y = shaftLength / 2;
    const head = new THREE.Mesh(new THREE.ConeGeometry(0.12 * length, headLength, 14), material);
    head.position.y = shaftLength + headLength / 2;
    const base = new THREE.Mesh(new THREE.SphereGeometry(0.07 * length, 12, 8), material);
    const arrow = new THREE.Group();
    arrow.add(shaft, head, base);
    arrow.position.copy(origin);
    arrow.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d);
    return arrow;
  }

  // field: {symmetry, vectors, singularities}; drawn as N-fold glyphs and index-coloured spheres.
  // uvMesh (optional): the refinement the solver made of the input; the glyphs then sit on its faces
  // (refinedGlyphSamples), each with its input face's vectors.
  setField(field, uvMesh = null) {
    this.clearField();
    if (!this.info || !field) return;
    this.field = field;
    const refined = refinedGlyphSamples(uvMesh, field.vectors, field.symmetry, this.info.faceCount);
    this.glyphSamples = refined ? { on: 'refined', faces: refined.info.faceCount } : { on: 'input', faces: this.info.faceCount };
    this.fieldGroup.add(refined ? buildFieldGlyphs(refined.info, refined.vectors, field.symmetry)
                                : buildFieldGlyphs(this.info, field.vectors, field.symmetry));
    const s = buildSingularities(this.info, field.singularities || [], field.symmetry);
    if (s) this.singularityGroup.add(s);
    this.applyVisibility();
  }

  clearField() {
    this.field = null;
    this.glyphSamples = null;
    for (const g of [this.fieldGroup, this.singularityGroup, this.streamlineGroup]) disposeChildren(g);
    this.requestRender();
  }

  // Everything drawn goes, with its GPU resources.
  clear() {
    if (this.surface && this.surface.material !== this.plainMaterial) this.plainMaterial.dispose();
    for (const g of [this.indexedGeometry, this.flatGeom, this.uvGeom]) if (g && (!this.surface || g !== this.surface.geometry)) g.dispose();
    this.indexedGeometry = null; this.flatGeom = null; this.uvGeom = null; this.uvMesh = null;
    if (this.proxy) { this.proxy.geometry.dispose(); this.meshGroup.remove(this.proxy); this.proxy = null; }
    if (this.proxyFinest) { this.proxyFinest.dispose(); this.proxyFinest = null; }
    this.moving = false;
    for (const g of this.groups) disposeChildren(g);
    this.surface = null; this.wireframe = null; this.info = null; this.uv = null; this.surfaceMode = 'plain'; this.field = null;
    this.requestRender();
  }

  ndc(clientX, clientY) {
    const r = this.canvas.getBoundingClientRect();
    return new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
  }

  // The mesh face under a client (CSS pixel) position: {face, point:[x,y,z]} or null.
  pick(clientX, clientY) {
    if (!this.surface) return null;
    this.raycaster.setFromCamera(this.ndc(clientX, clientY), this.camera);
    const hit = this.raycaster.intersectObject(this.surface, false)[0];
    if (!hit) return null;
    // On the refined mesh of a checker view, a face id is the refined face's: its input face is picked.
    const face = this.uvGeom && this.surface.geometry === this.uvGeom ? this.uvMesh.parentFace[hit.faceIndex] : hit.faceIndex;
    return { face, point: hit.point.toArray() };
  }

  // Where the eye ray through a client position meets the plane of face f (null if parallel/behind).
  rayOnFacePlane(clientX, clientY, f) {
    const n = new THREE.Vector3().fromArray(this.info.normals, 3 * f);
    const c = new THREE.Vector3().fromArray(this.info.centroids, 3 * f);
    this.raycaster.setFromCamera(this.ndc(clientX, clientY), this.camera);
    const p = this.raycaster.ray.intersectPlane(new THREE.Plane().setFromNormalAndCoplanarPoint(n, c),
      new THREE.Vector3());
    return p ? p.toArray() : null;
  }

  // Client position (CSS pixels) of face f's centroid; the face may be hidden there (see pick).
  faceScreenPosition(f) {
    if (!this.info || !(f >= 0 && f < this.info.faceCount)) return null;
    const c = new THREE.Vector3().fromArray(this.info.centroids, 3 * f).project(this.camera);
    const r = this.canvas.getBoundingClientRect();
    return { x: r.left + (c.x + 1) / 2 * r.width, y: r.top + (1 - c.y) / 2 * r.height };
  }

  dispose() {
    this.clear();
    if (this.checker) this.checker.dispose();
    for (const o of this.warmObjects || []) o.traverse((x) => { x.geometry?.dispose(); if (x.material) x.material.dispose(); });
    this.warmObjects = null;
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.renderer.dispose();
    this.canvas.remove();
  }
}

// A coarse stand-in of a mesh for orbiting: vertices clustered on a uniform grid over the bounding box
// (cell = the average of its vertices), triangles whose corners fall in three different cells kept.
// O(#V + #F) in typed arrays. The cell size h comes from the area A: a surface crosses about
// 1.5·A/h² cells of size h (a plane with unit normal n crosses (|n_x| + |n_y| + |n_z|)·A/h², 1.5 on
// average over directions), and a triangulated grid has about two triangles per vertex, so
// h = √(3A / targetFaces) gives about `targetFaces` faces.
export function clusterDecimate(positions, indices, bbox, targetFaces) {
  let area = 0;
  for (let f = 0; f < indices.length; f += 3) {
    const a = 3 * indices[f], b = 3 * indices[f + 1], c = 3 * indices[f + 2];
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    area += 0.5 * Math.sqrt(nx * nx + ny * ny + nz * nz);
  }
  const ext = [0, 1, 2].map((k) => Math.max(bbox.max[k] - bbox.min[k], 1e-12));
  const size = Math.max(Math.sqrt(3 * area / Math.max(1, targetFaces)), Math.max(...ext) / 4096, 1e-12);
  const dims = ext.map((e) => Math.max(1, Math.ceil(e / size)));
  const V = positions.length / 3, F = indices.length / 3;
  const cellOf = new Int32Array(V);
  const ids = new Map();
  const sum = [];
  for (let v = 0; v < V; v++) {
    let key = 0;
    for (let k = 0; k < 3; k++) key = key * (dims[k] + 1) + Math.min(dims[k], Math.floor((positions[3 * v + k] - bbox.min[k]) / size));
    let id = ids.get(key);
    if (id === undefined) { id = ids.size; ids.set(key, id); sum.push(0, 0, 0, 0); }
    cellOf[v] = id;
    sum[4 * id] += positions[3 * v]; sum[4 * id + 1] += positions[3 * v + 1]; sum[4 * id + 2] += positions[3 * v + 2]; sum[4 * id + 3]++;
  }
  const C = ids.size;
  const pos = new Float32Array(3 * C);
  for (let c = 0; c < C; c++) for (let k = 0; k < 3; k++) pos[3 * c + k] = sum[4 * c + k] / sum[4 * c + 3];
  const tri = new Uint32Array(3 * F);
  let m = 0;
  for (let f = 0; f < F; f++) {
    const a = cellOf[indices[3 * f]], b = cellOf[indices[3 * f + 1]], c = cellOf[indices[3 * f + 2]];
    if (a === b || b === c || a === c) continue;
    tri[m++] = a; tri[m++] = b; tri[m++] = c;
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setIndex(new THREE.BufferAttribute(tri.slice(0, m), 1));
  return g;
}

// A selected curve's points: small spheres, the selected point larger and red.
function buildHandles(points, radius, selectedPoint) {
  const geometry = new THREE.SphereGeometry(radius, 12, 8);
  const material = new THREE.MeshStandardMaterial({ roughness: 0.5, metalness: 0 });
  const mesh = new THREE.InstancedMesh(geometry, material, points.length);
  const m = new THREE.Matrix4();
  const normal = new THREE.Color(kPalette.handle), chosen = new THREE.Color(kPalette.handleSelected);
  points.forEach((p, i) => {
    m.makeTranslation(p[0], p[1], p[2]);
    if (i === selectedPoint) m.scale(new THREE.Vector3(1.6, 1.6, 1.6));
    mesh.setMatrixAt(i, m);
    mesh.setColorAt(i, i === selectedPoint ? chosen : normal);
  });
  mesh.name = 'curve-handles';
  return mesh;
}

// A stand-in of F faces (unit frames on a strip) for warming the builders' loops up.
function syntheticFaces(F) {
  const centroids = new Float32Array(3 * F), normals = new Float32Array(3 * F), edgeLength = new Float32Array(F).fill(1), faceSize = edgeLength;
  const axes = new Float32Array(6 * F), vectors = new Float32Array(12 * F);
  for (let f = 0; f < F; f++) {
    centroids[3 * f] = f; normals[3 * f + 2] = 1;
    axes[6 * f] = 1 + (f % 7) / 7; axes[6 * f + 4] = 0.5;
    for (let k = 0; k < 4; k++) { vectors[12 * f + 3 * k] = Math.cos(k * Math.PI / 2); vectors[12 * f + 3 * k + 1] = Math.sin(k * Math.PI / 2); }
  }
  return { faceCount: F, vertexCount: 3 * F, centroids, normals, edgeLength, faceSize, meanEdge: 1, axes, vectors,
    bbox: { min: [0, 0, 0], max: [F, 1, 1], diag: F } };
}

function disposeObject(o) {
  o.traverse((x) => { x.geometry?.dispose(); if (x.material) x.material.dispose(); });
}

function disposeChildren(group) {
  for (const child of [...group.children]) {
    group.remove(child);
    child.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) (Array.isArray(o.material) ? o.material : [o.material]).forEach((m) => m.dispose());
      if (o.dispose && o.isInstancedMesh) o.dispose();
    });
  }
}
