/**
 * The Regions panel's server work: automatic segmentation, drawn shapes (POST, then PUT of the whole list),
 * merges, and loading a segmentation's label map and region picture.
 *
 * Requests run one after the other (`enqueue`), with a refusal shown in the notice. The 16-bit label PNG
 * is decoded, and the dimming mask of a selection built, in labels-worker.js; both images come through
 * api.js. Two guards drop answers that are no longer wanted: a load stamps a ticket, and answers for an
 * older ticket are dropped (a load replaced by a newer one); and every piece of work stamps the panel's
 * reset count (`state.resets`, counted by `removeAll`, which a new photo also calls), so that nothing asked
 * for before the last reset lands on the new photo or the emptied panel.
 */

import { adopt, idOf, shownStyle } from './state.js';

/** The label worker behind a promise per request. */
function createLabelWorker() {
  const worker = new Worker(new URL('./labels-worker.js', import.meta.url), { type: 'module' });
  const waiting = new Map();
  let ticket = 0;
  worker.addEventListener('message', (event) => {
    const entry = waiting.get(event.data.ticket);
    if (!entry) return;
    waiting.delete(event.data.ticket);
    if (event.data.type === 'error') entry.reject(new Error(event.data.message));
    else entry.resolve(event.data);
  });
  const ask = (message, transfer = []) => new Promise((resolve, reject) => {
    ticket += 1;
    waiting.set(ticket, { resolve, reject });
    worker.postMessage({ ...message, ticket }, transfer);
  });
  return { ask, terminate: () => worker.terminate() };
}

/**
 * @param {object} state the panel's state (state.js)
 * @param {{api: ReturnType<import('../api.js').createApi>, pictures: ReturnType<import('./drawing.js').createPictures>,
 *          container: HTMLElement, stage: HTMLCanvasElement,
 *          overlay: ReturnType<import('../overlay.js').createOverlay>,
 *          notice: ReturnType<import('../notice.js').createNotice>,
 *          changed: () => void, onSelect: (entry: object|null) => void}} parts
 *   `changed`: the regions or their styles changed; `onSelect`: the style shown changed (null: none)
 */
export function createSegmentation(state, { api, pictures, container, stage, overlay, notice, changed, onSelect }) {
  const worker = createLabelWorker();
  let queue = Promise.resolve();
  let ticket = 0; // the latest segmentation load; older answers are dropped

  const imagePath = () => `/images/${encodeURIComponent(state.image.id)}/segmentations`;

  /** Rebuild the dimming mask of the selection (none without a selection). */
  async function refreshMask() {
    const selectedIds = state.selected.map((name) => idOf(state, name)).filter((id) => id !== undefined);
    if (!state.labels || !selectedIds.length) {
      pictures.mask = null;
      overlay.redraw();
      return;
    }
    const wanted = ticket;
    try {
      const { width, height, pixels } = await worker.ask({ type: 'mask', selected: selectedIds });
      const bitmap = await createImageBitmap(new ImageData(pixels, width, height));
      if (wanted === ticket) pictures.mask = bitmap;
    } catch (err) {
      notice.error(`The selection could not be shown: ${err.message}`);
    }
    overlay.redraw();
  }

  /**
   * Show a segmentation resource: its label map and region picture.
   *
   * @param {object} resource
   * @param {() => boolean} [stale] true once the panel was reset since this work was asked for
   */
  async function load(resource, stale = () => false) {
    if (stale()) return;
    const wanted = ++ticket;
    adopt(state, resource);
    const [labels, picture] = await Promise.all([
      api.fetchBlob(resource.labels_url).then(({ blob }) => blob.arrayBuffer())
        .then((buffer) => worker.ask({ type: 'load', buffer }, [buffer])),
      api.fetchBlob(resource.overlay_url).then(({ blob }) => createImageBitmap(blob)),
    ]);
    if (wanted !== ticket || stale()) return;
    state.labels = labels;
    pictures.overlay = picture;
    stage.dataset.regions = String(resource.regions.length);
    stage.dataset.segmentation = resource.id;
    changed();
    await refreshMask();
    onSelect(shownStyle(state));
  }

  /**
   * Run server work one after the other, with the refusal shown in the notice. Work asked for before the
   * panel's last reset is not started, and its answers and refusals are dropped: `work` is given `stale()`,
   * true once the panel was reset since, to ask after every answer before it changes the state.
   *
   * @param {string} what the start of the refusal's message
   * @param {(stale: () => boolean) => Promise<void>} work
   */
  function enqueue(what, work) {
    const asked = state.resets;
    const stale = () => asked !== state.resets;
    queue = queue.then(() => (stale() ? undefined : work(stale))).catch((err) => {
      if (!stale()) notice.error(`${what}: ${err.message}`);
    }).finally(() => {
      container.classList.remove('is-busy');
    });
    container.classList.add('is-busy');
    return queue;
  }

  /** The current segmentation with the merges made on it replayed; null once the panel was reset. */
  async function replayMerges(stale) {
    let resource = state.segmentation;
    for (const group of state.merges) {
      const ids = group.map((name) => resource.regions.find((r) => r.name === name)?.id).filter((id) => id !== undefined);
      if (ids.length < 2) continue;
      resource = (await api.request('POST', `${imagePath()}/${encodeURIComponent(resource.id)}/merge`,
        { json: { regions: ids } })).body;
      if (stale()) return null;
    }
    return resource;
  }

  /** Drop the segmentation's pictures, selection and styles (not its shapes). */
  function clearDisplay() {
    ticket += 1;
    state.labels = null;
    pictures.overlay = null;
    pictures.mask = null;
    pictures.map = null;
    state.selected = [];
    state.styles.clear();
    delete stage.dataset.regions;
    delete stage.dataset.segmentation;
    changed();
    onSelect(null);
    overlay.redraw();
  }

  /** Send the shapes drawn (the whole list) and load the map the server replays from them. */
  function submitShapes() {
    return enqueue('The regions could not be drawn', async (stale) => {
      const sent = [...state.shapes];
      try {
        let resource;
        const { base } = state;
        const edited = state.segmentation && state.segmentation.id !== base?.id ? state.segmentation : null;
        if (!sent.length) {
          state.merges = [];
          if (base) {
            // Every shape drawn over the automatic segmentation is taken back: it is shown again.
            state.mode = 'auto';
            state.base = null;
            await load(base, stale);
            if (edited) forget(edited);
            return;
          }
          state.segmentation = null;
          state.mode = null;
          clearDisplay();
          return;
        }
        const json = base ? { shapes: sent, base: base.id } : { shapes: sent };
        const replace = state.mode === 'shapes' && edited;
        if (replace) {
          resource = (await api.request('PUT', `${imagePath()}/${encodeURIComponent(edited.id)}`,
            { json })).body;
        } else {
          resource = (await api.request('POST', imagePath(), { json })).body;
        }
        if (stale()) return;
        if (!replace) state.mode = 'shapes';
        state.segmentation = resource;
        const merged = await replayMerges(stale);
        if (merged) await load(merged, stale);
      } catch (err) {
        // The refused shape is dropped so the list matches the server's map again.
        if (!stale()) state.shapes = state.shapes.filter((shape) => !(sent.includes(shape) && state.pending.includes(shape)));
        throw err;
      } finally {
        state.pending = state.pending.filter((shape) => !sent.includes(shape));
        overlay.redraw();
      }
    });
  }

  /** Delete a segmentation nothing shows any more (the shapes once drawn over a base); failures are moot. */
  function forget(resource) {
    api.request('DELETE', `${imagePath()}/${encodeURIComponent(resource.id)}`).catch(() => {});
  }

  function addShape(shape) {
    state.shapes.push(shape);
    state.pending.push(shape);
    overlay.redraw();
    submitShapes();
  }

  /** The last shape is taken back. */
  function undoShape() {
    state.shapes.pop();
    submitShapes();
  }

  /**
   * Divide the photo automatically; drawn shapes, merges, styles and the selection are dropped.
   *
   * @param {{method: string, granularity: number}} body
   */
  function autoSegment(body) {
    if (!state.image) return;
    enqueue('The photo could not be segmented', async (stale) => {
      const resource = (await api.request('POST', imagePath(), { json: body })).body;
      if (stale()) return;
      state.mode = 'auto';
      state.base = null;
      state.shapes = [];
      state.merges = [];
      state.styles.clear();
      state.selected = [];
      await load(resource, stale);
      if (!stale()) notice.info(`The photo is divided into ${resource.regions.length} regions.`);
    });
  }

  /** Merge the selected regions into one (replayed after the shapes while they are drawn ones). */
  function merge() {
    const chosen = [...state.selected];
    const ids = chosen.map((name) => idOf(state, name)).filter((id) => id !== undefined);
    if (ids.length < 2) return;
    enqueue('The regions could not be merged', async (stale) => {
      const resource = (await api.request('POST', `${imagePath()}/${encodeURIComponent(state.segmentation.id)}/merge`,
        { json: { regions: ids } })).body;
      if (stale()) return;
      if (state.mode === 'shapes') state.merges.push(chosen);
      const survivor = resource.regions.find((r) => chosen.includes(r.name));
      state.selected = survivor ? [survivor.name] : [];
      await load(resource, stale);
    });
  }

  /** Forget the segmentation and every shape; anything still asked of the server for them is dropped. */
  function removeAll() {
    state.resets += 1;
    state.pending = [];
    state.segmentation = null;
    state.mode = null;
    state.base = null;
    state.shapes = [];
    state.merges = [];
    state.draft = null;
    clearDisplay();
  }

  /**
   * Show the stored segmentation `segId` again (a project's: a reload, undo / redo). With `replay`, or when it
   * is gone, the drawn shapes of the state are sent again so the map matches them.
   */
  function reload(segId, { replay = false } = {}) {
    return enqueue('The regions could not be restored', async (stale) => {
      let resource = null;
      try {
        if (segId) resource = (await api.request('GET', `${imagePath()}/${encodeURIComponent(segId)}`)).body;
      } catch (err) {
        if (err.status !== 404 || !state.shapes.length) throw err;
      }
      if (!resource && !state.shapes.length) return;
      if (stale()) return;
      if (resource && !replay) {
        await load(resource, stale);
        return;
      }
      state.segmentation = resource;
      if (!resource) state.mode = 'shapes';
      const sent = [...state.shapes];
      resource = resource
        ? (await api.request('PUT', `${imagePath()}/${encodeURIComponent(resource.id)}`, { json: { shapes: sent } })).body
        : (await api.request('POST', imagePath(), { json: { shapes: sent } })).body;
      if (stale()) return;
      state.segmentation = resource;
      const merged = await replayMerges(stale);
      if (merged) await load(merged, stale);
    });
  }

  return {
    addShape, undoShape, autoSegment, merge, removeAll, refreshMask, reload, destroy: () => worker.terminate(),
  };
}
