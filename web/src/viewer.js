// Viewer: the three.js scene of the design tool — camera framed from the bounding box, OrbitControls,
// render on demand, picking (Raycaster in NDC), and the drawables: the shaded mesh (flat normals), its
// wireframe, constraint arrows, field glyphs and singularities. clear() disposes what it drew.
// Knows nothing of the UI or the solver: App hands it plain arrays.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { buildFieldGlyphs, buildSingularities } from './field_view.js';

const kSurfaceColor = 0xd9d4c7;
const kWireColor = 0x2b2b2b;
const kArrowColor = 0xc2187a;
const kArrowSelectedColor = 0xff7f0e;
const kPreviewColor = 0x8e44ad;
const kFov = 35;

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

    this.meshGroup = new THREE.Group();
    this.constraintGroup = new THREE.Group();
    this.fieldGroup = new THREE.Group();
    this.previewGroup = new THREE.Group();
    this.scene.add(this.meshGroup, this.constraintGroup, this.fieldGroup, this.previewGroup);

    this.surface = null;
    this.wireframe = null;
    this.info = null;
    this.wireframeVisible = false;
    this.raycaster = new THREE.Raycaster();
    this.renderPending = false;
    this.frames = 0;

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.renderPending) return;
    this.renderPending = true;
    requestAnimationFrame(() => {
      this.renderPending = false;
      this.renderer.render(this.scene, this.camera);
      this.frames++;
    });
  }

  // positions #V·3, indices #F·3; info from computeMeshInfo. Replaces everything drawn before.
  setMesh(positions, indices, info) {
    this.clear();
    this.info = info;
    const indexed = new THREE.BufferGeometry();
    indexed.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    indexed.setIndex(new THREE.BufferAttribute(indices, 1));
    // Non-indexed copy: triangle i of the geometry is face i of the mesh (the raycaster's faceIndex),
    // and computeVertexNormals gives flat normals.
    const flat = indexed.toNonIndexed();
    flat.computeVertexNormals();
    const material = new THREE.MeshStandardMaterial({
      color: kSurfaceColor, roughness: 0.85, metalness: 0, flatShading: true, side: THREE.DoubleSide,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,   // lines drawn on it stay visible
    });
    this.surface = new THREE.Mesh(flat, material);
    const wire = new THREE.WireframeGeometry(indexed);
    this.wireframe = new THREE.LineSegments(wire, new THREE.LineBasicMaterial({
      color: kWireColor, transparent: true, opacity: 0.18, depthWrite: false,
    }));
    this.wireframe.visible = this.wireframeVisible;
    indexed.dispose();
    this.meshGroup.add(this.surface, this.wireframe);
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
    // 0.8: a bounding sphere is loose around most shapes; the mesh itself still fits.
    const dist = radius / Math.sin(Math.min(vfov, hfov) / 2) * 0.8;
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
    if (this.wireframe) this.wireframe.visible = visible;
    this.requestRender();
  }

  // constraints: [{id, face, direction}]; the selected one is drawn in another colour.
  setConstraints(constraints, selectedId) {
    disposeChildren(this.constraintGroup);
    if (!this.info) return;
    for (const c of constraints) {
      this.constraintGroup.add(this.makeArrow(c.face, c.direction,
        c.id === selectedId ? kArrowSelectedColor : kArrowColor));
    }
    this.requestRender();
  }

  // The arrow being dragged (null to hide).
  setPreview(face, direction) {
    disposeChildren(this.previewGroup);
    if (face !== null && direction) this.previewGroup.add(this.makeArrow(face, direction, kPreviewColor));
    this.requestRender();
  }

  // A solid arrow (shaft + head) lying on face f along `direction`, a few faces long: lines are 1 px
  // in WebGL, too thin to see among the field glyphs.
  makeArrow(face, direction, color) {
    const info = this.info;
    const n = new THREE.Vector3().fromArray(info.normals, 3 * face);
    const h = info.edgeLength[face];
    const length = Math.min(4 * Math.max(h, info.meanEdge), 0.08 * info.bbox.diag);   // a few faces, at most 8% of the size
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
  setField(field) {
    this.clearField();
    if (!this.info || !field) return;
    this.fieldGroup.add(buildFieldGlyphs(this.info, field.vectors, field.symmetry));
    const s = buildSingularities(this.info, field.singularities || [], field.symmetry);
    if (s) this.fieldGroup.add(s);
    this.requestRender();
  }

  clearField() { disposeChildren(this.fieldGroup); this.requestRender(); }

  // Everything drawn goes, with its GPU resources.
  clear() {
    for (const g of [this.meshGroup, this.constraintGroup, this.fieldGroup, this.previewGroup]) {
      disposeChildren(g);
    }
    this.surface = null; this.wireframe = null; this.info = null;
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
    return hit ? { face: hit.faceIndex, point: hit.point.toArray() } : null;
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
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.renderer.dispose();
    this.canvas.remove();
  }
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
