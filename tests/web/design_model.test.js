// DesignModel (web/src/design_model.js): every edit is exactly one undo step; an edit that changes
// nothing is none (an edit field's 'change' can arrive twice — typed, then blurred).
import test from 'node:test';
import assert from 'node:assert/strict';
import { DesignModel } from '../../web/src/design_model.js';

test('updateItem: one undo step per change, none for a repeat of the same value', () => {
  const m = new DesignModel();
  m.reset(10);
  const f = m.addFrame(3, [1, 0, 0], [0, 1, 0], 0.1, 0.2);
  const depth = () => m.undoStack.length;
  const d0 = depth();
  m.updateItem(f.id, { l1: 0.3 });
  assert.equal(depth(), d0 + 1);
  m.updateItem(f.id, { l1: 0.3 });                  // the same again: no step
  m.updateItem(f.id, { d2: [0, 1, 0] });            // d2 unchanged (arrays compared by value): no step
  assert.equal(depth(), d0 + 1);
  m.updateItem(f.id, { d2: [0.6, 0.8, 0] });
  assert.equal(depth(), d0 + 2);
  m.undo();
  assert.deepEqual(m.items[0].d2, [0, 1, 0]);
  m.undo();
  assert.equal(m.items[0].l1, 0.1);
  // Removing an optional number that is not there is no edit either.
  const d = m.addDirection(5, [1, 0, 0]);
  const d1 = depth();
  m.updateItem(d.id, { length: null });
  assert.equal(depth(), d1);
  m.updateItem(d.id, { length: 2 });
  m.updateItem(d.id, { length: null });
  assert.equal(depth(), d1 + 2);
  assert.equal('length' in m.items.find((x) => x.id === d.id), false);
});
