// Direction tool: press on a face and drag; the direction is the projection of (drag end − start) onto
// that face's plane. Drag end = where the eye ray meets the face plane (so a drag past the silhouette
// still works), else the surface point under the pointer. A press without a drag is a click on a face.
// Listens in the capture phase on the viewport and stops the events it uses, so OrbitControls (on the
// canvas) does not also rotate.
import { projectOntoFace, norm } from './mesh_info.js';

const kMinDragPx = 5;   // shorter drags are clicks: a hand-held mouse jitters by a few pixels

export class DirectionTool {
  // onDirection(face, unitDirection[3]); onClick(face)
  constructor(viewer, { onDirection, onClick }) {
    this.viewer = viewer;
    this.onDirection = onDirection;
    this.onClick = onClick;
    this.active = false;
    this.drag = null;
    const el = viewer.container;
    el.addEventListener('pointerdown', (e) => this.down(e), { capture: true });
    el.addEventListener('pointermove', (e) => this.move(e), { capture: true });
    el.addEventListener('pointerup', (e) => this.up(e, true), { capture: true });
    el.addEventListener('pointercancel', (e) => this.up(e, false), { capture: true });
  }

  setActive(active) { this.active = active; if (!active) this.abort(); }

  down(e) {
    if (!this.active || e.button !== 0 || this.drag) return;
    const hit = this.viewer.pick(e.clientX, e.clientY);
    if (!hit) return;                       // off the mesh: let OrbitControls rotate
    e.stopPropagation();
    e.preventDefault();
    this.viewer.container.setPointerCapture(e.pointerId);
    this.drag = { pointerId: e.pointerId, face: hit.face, start: hit.point, x: e.clientX, y: e.clientY, d: null };
  }

  move(e) {
    const drag = this.drag;
    if (!drag || e.pointerId !== drag.pointerId) return;
    e.stopPropagation();
    drag.d = this.directionAt(e.clientX, e.clientY);
    const far = Math.hypot(e.clientX - drag.x, e.clientY - drag.y) >= kMinDragPx;
    this.viewer.setPreview(far && drag.d ? drag.face : null, drag.d);
  }

  up(e, commit) {
    const drag = this.drag;
    if (!drag || e.pointerId !== drag.pointerId) return;
    e.stopPropagation();
    this.drag = null;
    this.viewer.setPreview(null, null);
    if (this.viewer.container.hasPointerCapture(e.pointerId)) this.viewer.container.releasePointerCapture(e.pointerId);
    if (!commit) return;
    const far = Math.hypot(e.clientX - drag.x, e.clientY - drag.y) >= kMinDragPx;
    const d = this.directionAt(e.clientX, e.clientY, drag);
    if (far && d) this.onDirection(drag.face, d);
    else if (!far) this.onClick(drag.face);
  }

  abort() {
    if (this.drag) this.viewer.setPreview(null, null);
    this.drag = null;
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
