/**
 * Global undo / redo of the studio's edits: a stack of snapshots of what the person edited (parameters,
 * regions and their styles, design elements, options), compared as JSON.
 *
 * The studio does not tell this module about every edit. `record()` is called after any input (and now and
 * then): when the snapshot's `key` differs from the last one's, the last snapshot goes on the undo stack and
 * the redo stack is dropped. A slider dragged for a second is therefore one step. The key leaves out what
 * the server adds later (a drawn region's segmentation id and numbering): a snapshot whose key is unchanged
 * replaces the current one, so its answer does not become a step of its own. `undo()` and `redo()` hand a
 * snapshot to `apply`, which may be asynchronous (regions load from the server); nothing is recorded until
 * it has settled, and the state it leaves is the new current snapshot.
 */

/**
 * @param {{capture: () => object, apply: (snapshot: object) => (Promise<void>|void),
 *          onChange?: (can: {undo: boolean, redo: boolean}) => void, limit?: number}} options
 */
export function createUndo({ capture, apply, key = (snapshot) => JSON.stringify(snapshot), onChange = () => {}, limit = 200 }) {
  let past = [];
  let future = [];
  let current = null; // JSON of the current snapshot
  let currentKey = null;
  let busy = false;

  function take() {
    const snapshot = capture();
    return { json: JSON.stringify(snapshot), key: key(snapshot) };
  }

  const tell = () => onChange({ undo: past.length > 0, redo: future.length > 0 });

  async function go(from, to) {
    if (busy || !from.length) return false;
    busy = true;
    to.push(current);
    current = from.pop();
    tell();
    try {
      await apply(JSON.parse(current));
    } finally {
      ({ json: current, key: currentKey } = take());
      busy = false;
      tell();
    }
    return true;
  }

  return {
    /** Take the state as it is now; a change since the last call becomes one undo step. */
    record() {
      if (busy) return false;
      const now = take();
      if (current === null || now.key === currentKey) {
        current = now.json;
        currentKey = now.key;
        return false;
      }
      past.push(current);
      if (past.length > limit) past = past.slice(past.length - limit);
      future = [];
      current = now.json;
      currentKey = now.key;
      tell();
      return true;
    },

    undo: () => go(past, future),
    redo: () => go(future, past),

    /** Forget every step (another project was opened); the state as it is now is the start. */
    reset() {
      past = [];
      future = [];
      if (!busy) ({ json: current, key: currentKey } = take());
      tell();
    },

    /** True while a snapshot is being applied. */
    busy: () => busy,
    canUndo: () => past.length > 0,
    canRedo: () => future.length > 0,
  };
}
