// Pointer tools on the surface. Every tool starts with a press on a face; a press without a drag is a
// click (onClick(face): selection). Listens in the capture phase on the viewport and stops the events
// it uses, so OrbitControls (on the canvas) does not also rotate; a press off the mesh orbits.
//   'direction', 'frame': drag on a face; the drag projected onto that face's plane is the direction
//       (drag end = where the eye ray meets the face plane, so a drag past the silhouette still works).
//       → onDirection(face, unitDirection)
//   'brush': paint faces whose centroid lies within `radius` (world units) of the pointer's surface
//       point, for as long as the button is down; a click paints one dab. → onStroke(faces[])
//   'curve': the pointer's surface points while dragging, at least `spacing` apart, become the curve's
//       points {face, bary, position}; bary in the index buffer's corner order. → onCurve(points[])
//   'orbit': only clicks are reported (selection); drags orbit.
// In every mode, the point handles of the selected curve (setHandles) come first: a press within
// kHandlePx of a visible handle drags that point along the surface (snapped: each position is a pick
// on the mesh) → onMovePoint(curveId, index, {face, bary}); a press without a drag → onPointClick(curveId, index).
import { projectOntoFace, norm } from './mesh_info.js';

const kMinDragPx = 5;   // shorter drags are clicks: a hand-held mouse jitters by a few pixels
const kHandlePx = 9;    // a press this close to a curve point's handle grabs it (the handle is drawn ~6 px wide)

export class SurfaceTools {
  constructor(viewer, handlers) {
    this.viewer = viewer;
    this.handlers = handlers;   // {onDirection, onStroke, onCurve, onClick, onMovePoint, onPointClick}
    this.handles = null;        // {id, points: [[x,y,z]...]}: the selected curve's points, or null
    this.mode = 'orbit';
    this.radius = 0;            // brush radius, world units
    this.drag = null;
    const el = viewer.container;
    el.addEventListener('pointerdown', (e) => this.down(e), { capture: true });
    el.addEventListener('pointermove', (e) => this.move(e), { capture: true });
    el.addEventListener('pointerup', (e) => this.up(e, true), { capture: true });
    el.addEventListener('pointercancel', (e) => this.up(e, false), { capture: true });
  }

  setMode(mode) { this.abort(); this.mode = mode; }

  setHandles(handles) { this.handles = handles && handles.points.length ? handles : null; }

  // The handle under a client position: its index, or -1. Handles hidden behind the surface do not count.
  handleAt(clientX, clientY) {
    if (!this.handles) return -1;
    const info = this.viewer.info;
    let best = -1, bestD = kHandlePx;
    this.handles.points.forEach((p, i) => {
      const q = this.viewer.worldToScreen(p);
      const d = Math.hypot(q.x - clientX, q.y - clientY);
      if (!(d <= bestD)) return;
      const hit = this.viewer.pick(q.x, q.y);   // occluded when the surface there is far in front of it
      if (hit && Math.hypot(hit.point[0] - p[0], hit.point[1] - p[1], hit.point[2] - p[2]) > 3 * info.meanEdge) return;
      best = i; bestD = d;
    });
    return best;
  }

  down(e) {
    if (e.button !== 0 || this.drag) return;
    const handle = this.handleAt(e.clientX, e.clientY);
    if (handle >= 0) {
      this.drag = { pointerId: e.pointerId, handle, curveId: this.handles.id, x: e.clientX, y: e.clientY, far: false, point: null };
      e.stopPropagation();
      e.preventDefault();
      this.viewer.container.setPointerCapture(e.pointerId);
      return;
    }
    if (this.mode === 'orbit') {
      // Watch for a click (picked on release: a pick costs a pass over every face, too much to pay at
      // the start of every orbit drag on a big mesh), but let OrbitControls have the drag.
      this.drag = { pointerId: e.pointerId, face: null, x: e.clientX, y: e.clientY, far: false };
      return;
    }
    const hit = this.viewer.pick(e.clientX, e.clientY);
    if (!hit) return;                       // off the mesh: let OrbitControls rotate
    const drag = { pointerId: e.pointerId, face: hit.face, start: hit.point, x: e.clientX, y: e.clientY, far: false };
    this.drag = drag;
    e.stopPropagation();
    e.preventDefault();
    this.viewer.container.setPointerCapture(e.pointerId);
    if (this.mode === 'brush') { drag.faces = new Set(); this.paint(hit.point, drag.faces); }
    if (this.mode === 'curve') { drag.points = []; this.addCurvePoint(hit, drag.points); }
  }

  move(e) {
    const drag = this.drag;
    if (!drag || e.pointerId !== drag.pointerId) return;
    drag.far = drag.far || Math.hypot(e.clientX - drag.x, e.clientY - drag.y) >= kMinDragPx;
    if (drag.handle !== undefined) { e.stopPropagation(); if (drag.far) this.movePoint(e, drag); return; }
    if (this.mode === 'orbit') return;
    e.stopPropagation();
    if (this.mode === 'direction' || this.mode === 'frame') {
      const d = this.directionAt(e.clientX, e.clientY);
      this.viewer.setPreview({ kind: 'arrow', face: drag.far && d ? drag.face : null, direction: d });
    } else if (this.mode === 'brush') {
      const hit = this.viewer.pick(e.clientX, e.clientY);
      if (hit) this.paint(hit.point, drag.faces);
    } else if (this.mode === 'curve') {
      const hit = this.viewer.pick(e.clientX, e.clientY);
      if (hit) this.addCurvePoint(hit, drag.points);
    }
  }

  up(e, commit) {
    const drag = this.drag;
    if (!drag || e.pointerId !== drag.pointerId) return;
    this.drag = null;
    const far = drag.far || Math.hypot(e.clientX - drag.x, e.clientY - drag.y) >= kMinDragPx;
    if (drag.handle !== undefined) {
      e.stopPropagation();
      this.viewer.setPreview(null);
      if (this.viewer.container.hasPointerCapture(e.pointerId)) this.viewer.container.releasePointerCapture(e.pointerId);
      if (!commit) return;
      if (far) { this.movePoint(e, drag); if (drag.point) this.handlers.onMovePoint?.(drag.curveId, drag.handle, drag.point); }
      else this.handlers.onPointClick?.(drag.curveId, drag.handle);
      return;
    }
    if (this.mode === 'orbit') {
      if (commit && !far) { const hit = this.viewer.pick(e.clientX, e.clientY); if (hit) this.handlers.onClick(hit.face); }
      return;
    }
    e.stopPropagation();
    this.viewer.setPreview(null);
    if (this.viewer.container.hasPointerCapture(e.pointerId)) this.viewer.container.releasePointerCapture(e.pointerId);
    if (!commit) return;
    if (this.mode === 'direction' || this.mode === 'frame') {
      const d = this.directionAt(e.clientX, e.clientY, drag);
      if (far && d) this.handlers.onDirection(drag.face, d);
      else if (!far) this.handlers.onClick(drag.face);
    } else if (this.mode === 'brush') {
      if (drag.faces.size) this.handlers.onStroke([...drag.faces]);
    } else if (this.mode === 'curve') {
      if (far && drag.points.length >= 2) this.handlers.onCurve(drag.points);
      else if (!far) this.handlers.onClick(drag.face);
    }
  }

  abort() {
    if (this.drag) this.viewer.setPreview(null);
    this.drag = null;
  }

  // A dragged curve point follows the surface under the pointer (off the mesh it stays where it was).
  movePoint(e, drag) {
    const hit = this.viewer.pick(e.clientX, e.clientY);
    if (!hit) return;
    drag.point = { face: hit.face, bary: barycentric(this.viewer.positions, this.viewer.indices, hit.face, hit.point) };
    const pts = this.handles.points.map((p, i) => (i === drag.handle ? hit.point : p));
    this.viewer.setPreview({ kind: 'polyline', points: pts });
  }

  // Brush: every face whose centroid is within the radius of p.
  paint(p, faces) {
    const info = this.viewer.info;
    const r2 = this.radius * this.radius;
    const c = info.centroids;
    for (let f = 0; f < info.faceCount; f++) {
      const dx = c[3 * f] - p[0], dy = c[3 * f + 1] - p[1], dz = c[3 * f + 2] - p[2];
      if (dx * dx + dy * dy + dz * dz <= r2) faces.add(f);
    }
    this.viewer.setPreview({ kind: 'faces', faces: [...faces] });
  }

  // Curve: a new point when it is at least `spacing` (a third of the mean edge) from the last one.
  addCurvePoint(hit, points) {
    const info = this.viewer.info;
    const last = points[points.length - 1];
    if (last && Math.hypot(hit.point[0] - last.position[0], hit.point[1] - last.position[1], hit.point[2] - last.position[2]) < info.meanEdge / 3) return;
    points.push({ face: hit.face, bary: barycentric(this.viewer.positions, this.viewer.indices, hit.face, hit.point), position: hit.point.slice() });
    this.viewer.setPreview({ kind: 'polyline', points: points.map((q) => q.position) });
  }

  // Unit direction in the start face's plane, or null when the drag has no in-plane component.
  directionAt(clientX, clientY, drag = this.drag) {
    const { face, start } = drag;
    let end = this.viewer.rayOnFacePlane(clientX, clientY, face);
    if (!end) { const hit = this.viewer.pick(clientX, clientY); end = hit && hit.point; }
    if (!end) return null;
    const d = projectOntoFace(this.viewer.info, face, [end[0] - start[0], end[1] - start[1], end[2] - start[2]]);
    const l = norm(d);
    const scale = this.viewer.info.bbox.diag || 1;
    if (!(l > 1e-9 * scale)) return null;
    return [d[0] / l, d[1] / l, d[2] / l];
  }
}

// Barycentric weights of point p (on or near face f) for the face's corners in index-buffer order,
// clamped to the triangle and summing to 1 (design file rule 6: each ≥ −1e-6, sum 1 ± 1e-6).
export function barycentric(positions, indices, f, p) {
  const P = (k) => { const v = indices[3 * f + k]; return [positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]]; };
  const a = P(0), b = P(1), c = P(2);
  const v0 = sub(b, a), v1 = sub(c, a), v2 = sub(p, a);
  const d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
  const den = d00 * d11 - d01 * d01;
  let w1 = den ? (d11 * d20 - d01 * d21) / den : 1 / 3;
  let w2 = den ? (d00 * d21 - d01 * d20) / den : 1 / 3;
  let w0 = 1 - w1 - w2;
  w0 = Math.max(0, w0); w1 = Math.max(0, w1); w2 = Math.max(0, w2);
  const s = w0 + w1 + w2 || 1;
  const out = [w0 / s, w1 / s, w2 / s];
  out[0] = 1 - out[1] - out[2];   // exact sum after rounding
  return out;
}

// The point of face f at barycentric weights w.
export function pointAt(positions, indices, f, w) {
  const out = [0, 0, 0];
  for (let k = 0; k < 3; k++) {
    const v = indices[3 * f + k];
    for (let c = 0; c < 3; c++) out[c] += w[k] * positions[3 * v + c];
  }
  return out;
}

function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
