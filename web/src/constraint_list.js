// The user's direction constraints with undo/redo. Plain data: [{id, face, direction:[x,y,z]}], the
// direction a unit 3D world vector in the face plane (DESIGN.md: designs hold world vectors).
// Every edit replaces the list (immutable snapshots), so undo/redo is a pair of stacks.

const kMaxHistory = 200;   // undo steps kept; a session rarely needs more, and snapshots are small

export class ConstraintList {
  constructor() {
    this.items = [];
    this.selectedId = null;
    this.undoStack = [];
    this.redoStack = [];
    this.nextId = 1;
    this.listeners = new Set();
  }

  onChange(fn) { this.listeners.add(fn); return () => this.listeners.delete(fn); }
  emit() { for (const fn of this.listeners) fn(this); }

  commit(items) {
    this.undoStack.push(this.items);
    if (this.undoStack.length > kMaxHistory) this.undoStack.shift();
    this.redoStack = [];
    this.items = items;
    if (!items.some((c) => c.id === this.selectedId)) this.selectedId = null;
    this.emit();
  }

  add(face, direction) {
    const c = { id: this.nextId++, face, direction: direction.slice() };
    // One direction per face: a new one on the same face replaces the old (the paper's A_d is per face).
    this.commit([...this.items.filter((x) => x.face !== face), c]);
    this.selectedId = c.id;
    this.emit();
    return c;
  }

  remove(id) {
    if (!this.items.some((c) => c.id === id)) return;
    this.commit(this.items.filter((c) => c.id !== id));
  }

  clear() { if (this.items.length) this.commit([]); }

  select(id) {
    this.selectedId = this.items.some((c) => c.id === id) ? id : null;
    this.emit();
  }

  undo() {
    if (!this.undoStack.length) return false;
    this.redoStack.push(this.items);
    this.items = this.undoStack.pop();
    if (!this.items.some((c) => c.id === this.selectedId)) this.selectedId = null;
    this.emit();
    return true;
  }

  redo() {
    if (!this.redoStack.length) return false;
    this.undoStack.push(this.items);
    this.items = this.redoStack.pop();
    if (!this.items.some((c) => c.id === this.selectedId)) this.selectedId = null;
    this.emit();
    return true;
  }

  // A new mesh: constraints refer to its faces no more, and history of the old mesh is meaningless.
  reset() {
    this.items = []; this.selectedId = null; this.undoStack = []; this.redoStack = [];
    this.emit();
  }

  get canUndo() { return this.undoStack.length > 0; }
  get canRedo() { return this.redoStack.length > 0; }
}
