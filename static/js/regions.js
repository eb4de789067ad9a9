/**
 * The Regions panel: divide the photo into regions and give regions their own style.
 *
 * Data first: `state` holds the segmentation resource the server answered, the shapes drawn (replayed by
 * the server with RegionMap.from_shapes, so the label map is always rebuilt from this list), the merges
 * made on top of them, the selection and the per-region styles. The overlay layer and the region list are
 * drawn from that data and nothing else.
 *
 * Per-region styles are kept by region *name*: ids are renumbered whenever the shapes are replayed, names
 * are not (every drawn region gets a unique name here). They become ids only in the painting request.
 *
 * Decoding the 16-bit label PNG and building the dimming mask run in labels-worker.js.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

const TOOLS = [
  { name: 'select', label: 'Select', help: 'Click a region to select it; Shift-click adds to the selection.' },
  { name: 'polygon', label: 'Polygon', help: 'Click the corners; click the first point again, double-click or press Enter to close. Esc cancels, Backspace removes the last point.' },
  { name: 'lasso', label: 'Lasso', help: 'Drag around an area.' },
  { name: 'brush', label: 'Brush', help: 'Paint onto the selected region, or a new one when none is selected.' },
  { name: 'eraser', label: 'Eraser', help: 'Paint pixels back into the background.' },
];
const METHODS = [['mean_shift', 'Mean shift'], ['slic', 'SLIC superpixels'], ['felzenszwalb', 'Felzenszwalb graph']];
const CLOSE_DISTANCE = 8; // CSS pixels from the first polygon point that close it
const MIN_STEP = 2; // CSS pixels between recorded freehand points
const STYLE_MAP_DEBOUNCE_MS = 250;

/** A region colour from the server ([r, g, b] floats 0..1 or bytes) as CSS. */
function cssColor(color) {
  if (!Array.isArray(color) || color.length < 3) return '#888';
  const scale = color.every((c) => c <= 1) ? 255 : 1;
  const [r, g, b] = color.map((c) => Math.round(Math.min(255, Math.max(0, c * scale))));
  return `rgb(${r}, ${g}, ${b})`;
}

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
 * @param {HTMLElement} container the panel body; its contents are replaced
 * @param {{api: ReturnType<import('./api.js').createApi>, overlay: ReturnType<import('./overlay.js').createOverlay>,
 *          stage: HTMLCanvasElement, notice: ReturnType<import('./notice.js').createNotice>,
 *          parameters: object[], onSelect?: (entry: {preset: string, style: object}|null) => void,
 *          onChange?: () => void, onToolChange?: (tool: string) => void,
 *          baseStyle?: () => {preset?: string, style?: object}}} options
 *   `onSelect` is told the selected region's style (null: no region selected, or one without a style);
 *   `onChange` is told whenever the segmentation, its regions or their styles change.
 */
export function createRegions(container, {
  api, overlay, stage, notice, parameters, onSelect = () => {}, onChange = () => {},
  onToolChange = () => {}, baseStyle = () => ({}),
}) {
  const state = {
    image: null, // {id, width, height}
    segmentation: null, // the server's resource
    mode: null, // 'auto' | 'shapes'
    shapes: [],
    merges: [], // [[name, ...]] replayed after the shapes
    labels: null, // {width, height, labels: Uint16Array} of the current segmentation
    selected: [], // region names, the first is the one whose style is shown
    styles: new Map(), // region name -> {preset, style}
    tool: 'select',
    draft: null, // the shape being drawn: {type, points, radius?}
    pending: [], // shapes sent, not answered yet
    hover: null,
    showRegions: true,
    showMap: false,
    nextName: 1,
  };
  const pictures = { overlay: null, mask: null, map: null };
  const worker = createLabelWorker();
  let queue = Promise.resolve();
  let ticket = 0; // the latest segmentation load; older answers are dropped
  let mapTimer = 0;
  let mapTicket = 0;

  // --- markup -----------------------------------------------------------------------------------------

  const method = el('select', { id: 'regions-method' },
    METHODS.map(([value, label]) => el('option', { value, textContent: label })));
  const granularity = el('input', {
    type: 'range', id: 'regions-granularity', min: 0, max: 1, step: 0.05, value: 0.5,
    'aria-valuetext': '0.5', 'aria-describedby': 'regions-granularity-help',
  });
  const granularityOut = el('output', { for: 'regions-granularity', className: 'regions-out', textContent: '0.50' });
  const segmentButton = el('button', { type: 'button', className: 'button button-secondary', id: 'regions-segment', textContent: 'Segment' });
  const toolButtons = new Map(TOOLS.map((tool) => [tool.name, el('button', {
    type: 'button', className: 'tool-button', dataset: { tool: tool.name }, title: tool.help,
    'aria-pressed': tool.name === state.tool ? 'true' : 'false', textContent: tool.label,
  })]));
  const toolHelp = el('p', { className: 'help', id: 'regions-tool-help', 'aria-live': 'polite' });
  const brushSize = el('input', {
    type: 'range', id: 'regions-brush-size', min: 1, max: 100, step: 1, value: 12, 'aria-valuetext': '12 px',
  });
  const brushOut = el('output', { for: 'regions-brush-size', className: 'regions-out', textContent: '12 px' });
  const undoButton = el('button', { type: 'button', className: 'link-button', id: 'regions-undo', textContent: 'Undo shape' });
  const mergeButton = el('button', { type: 'button', className: 'link-button', id: 'regions-merge', textContent: 'Merge selected' });
  const clearButton = el('button', { type: 'button', className: 'link-button', id: 'regions-clear', textContent: 'Remove regions' });
  const summary = el('p', { className: 'hint', id: 'regions-summary', 'aria-live': 'polite' });
  const list = el('ul', { className: 'region-list', id: 'region-list', 'aria-label': 'Regions' });
  const showRegions = el('input', { type: 'checkbox', id: 'regions-show', checked: true });
  const showMap = el('input', { type: 'checkbox', id: 'regions-show-map' });
  const mapParam = el('select', { id: 'regions-map-param', 'aria-label': 'Parameter shown on the map' },
    parameters.map((p) => el('option', { value: p.name, textContent: p.label })));
  const mapLegend = el('p', { className: 'help', id: 'regions-map-legend', 'aria-live': 'polite' });

  container.replaceChildren(
    el('fieldset', { className: 'regions-group' }, [
      el('legend', { textContent: 'Automatic' }),
      el('div', { className: 'regions-grid' }, [
        el('label', { for: 'regions-method', textContent: 'Method' }), method,
        el('label', { for: 'regions-granularity', textContent: 'Granularity' }),
        el('span', { className: 'regions-range' }, [granularity, granularityOut]),
      ]),
      el('p', { className: 'help', id: 'regions-granularity-help', textContent: 'Higher gives more, smaller regions.' }),
      segmentButton,
    ]),
    el('fieldset', { className: 'regions-group' }, [
      el('legend', { textContent: 'Draw' }),
      el('div', { className: 'tool-row', role: 'toolbar', 'aria-label': 'Region tools' }, [...toolButtons.values()]),
      toolHelp,
      el('div', { className: 'regions-grid' }, [
        el('label', { for: 'regions-brush-size', textContent: 'Brush' }),
        el('span', { className: 'regions-range' }, [brushSize, brushOut]),
      ]),
      el('div', { className: 'regions-actions' }, [undoButton, mergeButton, clearButton]),
    ]),
    summary,
    list,
    el('div', { className: 'regions-toggles' }, [
      el('label', { className: 'check' }, [showRegions, ' Show regions']),
      el('label', { className: 'check' }, [showMap, ' Show propagated map of']),
      mapParam,
    ]),
    mapLegend,
  );

  // --- derived data -----------------------------------------------------------------------------------

  const regionList = () => state.segmentation?.regions ?? [];
  const idOf = (name) => regionList().find((r) => r.name === name)?.id;
  const names = () => new Set(regionList().map((r) => r.name));

  /** The region at an image point, or null outside the image or without labels. */
  function regionAt(point) {
    const { labels } = state;
    if (!labels) return null;
    const col = Math.round(point.x);
    const row = Math.round(point.y);
    if (col < 0 || row < 0 || col >= labels.width || row >= labels.height) return null;
    const id = labels.labels[row * labels.width + col];
    return regionList().find((r) => r.id === id) ?? null;
  }

  /** Region ids as the shapes replay numbers them before renumbering (0 background, then by creation). */
  function replayId(name) {
    const created = ['background'];
    for (const shape of state.shapes) {
      if (shape.type !== 'eraser' && (shape.region === undefined || shape.region === 'new')) created.push(shape.name);
    }
    const id = created.indexOf(name);
    return id < 0 ? null : id;
  }

  function newName() {
    const taken = new Set([...names(), ...state.shapes.map((s) => s.name).filter(Boolean)]);
    let name;
    do {
      name = `Region ${state.nextName}`;
      state.nextName += 1;
    } while (taken.has(name));
    return name;
  }

  function stylesById() {
    const out = {};
    for (const region of regionList()) {
      const entry = state.styles.get(region.name);
      if (!entry) continue;
      out[String(region.id)] = Object.keys(entry.style).length
        ? { preset: entry.preset, style: { ...entry.style } } : { preset: entry.preset };
    }
    return out;
  }

  // --- drawing ----------------------------------------------------------------------------------------

  function tracePath(ctx, points, closed) {
    ctx.beginPath();
    points.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    if (closed) ctx.closePath();
  }

  function drawShape(ctx, shape, px, { hover = null, draft = false } = {}) {
    const points = hover && shape.type === 'polygon' ? [...shape.points, [hover.x, hover.y]] : shape.points;
    if (!points.length) return;
    if (shape.type === 'brush' || shape.type === 'eraser') {
      ctx.lineCap = 'round';
      ctx.lineJoin = 'round';
      ctx.lineWidth = Math.max(shape.radius * 2, px);
      ctx.strokeStyle = shape.type === 'eraser' ? 'rgba(20, 20, 20, 0.55)' : 'rgba(255, 214, 10, 0.5)';
      tracePath(ctx, points.length === 1 ? [points[0], points[0]] : points, false);
      ctx.stroke();
      return;
    }
    const closed = !draft || shape.type === 'lasso';
    if (closed) {
      ctx.fillStyle = 'rgba(255, 214, 10, 0.22)';
      tracePath(ctx, points, true);
      ctx.fill();
    }
    ctx.lineJoin = 'round';
    for (const [color, width] of [['rgba(0, 0, 0, 0.7)', 3], ['#ffd60a', 1.5]]) {
      ctx.strokeStyle = color;
      ctx.lineWidth = width * px;
      tracePath(ctx, points, closed);
      ctx.stroke();
    }
    if (draft && shape.type === 'polygon') {
      shape.points.forEach(([x, y], i) => {
        ctx.beginPath();
        ctx.arc(x, y, (i === 0 ? 5 : 3) * px, 0, Math.PI * 2);
        ctx.fillStyle = i === 0 ? '#ffd60a' : '#ffffff';
        ctx.fill();
        ctx.lineWidth = px;
        ctx.strokeStyle = '#000';
        ctx.stroke();
      });
    }
  }

  function drawLayer(ctx, { scale, image }) {
    const px = 1 / scale;
    const { width, height } = image;
    ctx.imageSmoothingEnabled = false;
    if (state.showMap && pictures.map) {
      ctx.globalAlpha = 0.85;
      ctx.drawImage(pictures.map, 0, 0, width, height);
      ctx.globalAlpha = 1;
    } else if (state.showRegions && pictures.overlay) {
      ctx.drawImage(pictures.overlay, 0, 0, width, height);
    }
    if (pictures.mask && state.selected.length) ctx.drawImage(pictures.mask, 0, 0, width, height);
    for (const shape of state.pending) drawShape(ctx, shape, px);
    if (state.draft) drawShape(ctx, state.draft, px, { hover: state.hover, draft: true });
    if (state.hover && (state.tool === 'brush' || state.tool === 'eraser')) {
      ctx.beginPath();
      ctx.arc(state.hover.x, state.hover.y, Number(brushSize.value), 0, Math.PI * 2);
      ctx.lineWidth = 1.5 * px;
      ctx.strokeStyle = '#fff';
      ctx.stroke();
    }
  }

  async function refreshMask() {
    const selectedIds = state.selected.map(idOf).filter((id) => id !== undefined);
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

  // --- the region list --------------------------------------------------------------------------------

  function describeStyle(name) {
    const entry = state.styles.get(name);
    if (!entry) return 'style from its neighbours';
    const edits = Object.keys(entry.style).length;
    return edits ? `${entry.preset} + ${edits} ${edits === 1 ? 'edit' : 'edits'}` : entry.preset;
  }

  let listRemovers = () => {};
  function renderList() {
    listRemovers();
    const removers = [];
    const items = regionList().map((region) => {
      const selected = state.selected.includes(region.name);
      const button = el('button', {
        type: 'button', className: 'region-button', 'aria-pressed': selected ? 'true' : 'false',
        dataset: { region: String(region.id) },
      }, [
        el('span', { className: 'region-swatch', style: `background: ${cssColor(region.color)}`, 'aria-hidden': 'true' }),
        el('span', { className: 'region-text' }, [
          el('span', { className: 'region-name', textContent: region.name }),
          el('span', { className: 'region-meta', textContent: describeStyle(region.name) }),
        ]),
      ]);
      removers.push(listen(button, 'click', (event) => select(region.name, { add: event.shiftKey || event.ctrlKey || event.metaKey })));
      const children = [button];
      if (state.styles.has(region.name)) {
        const clear = el('button', {
          type: 'button', className: 'icon-button region-clear', textContent: '×',
          'aria-label': `Remove the style of ${region.name}`, title: 'Remove its style',
        });
        removers.push(listen(clear, 'click', () => {
          state.styles.delete(region.name);
          changed();
          if (state.selected[0] === region.name) onSelect(null);
          list.querySelector(`[data-region="${region.id}"]`)?.focus();
        }));
        children.push(clear);
      }
      return el('li', { className: 'region-item', dataset: { name: region.name } }, children);
    });
    list.replaceChildren(...items);
    listRemovers = combine(removers);

    const count = regionList().length;
    const styled = regionList().filter((r) => state.styles.has(r.name)).length;
    summary.textContent = !state.segmentation
      ? 'No regions: the whole photo is painted in one style. Segment it or draw a region.'
      : `${count} ${count === 1 ? 'region' : 'regions'}, ${styled} with a style of ${styled === 1 ? 'its' : 'their'} own. `
        + 'Select one, then pick a style or change parameters.';
    undoButton.disabled = !(state.mode === 'shapes' && state.shapes.length);
    mergeButton.disabled = state.selected.length < 2;
    clearButton.disabled = !state.segmentation;
    showMap.disabled = !styled;
    if (!styled && state.showMap) setShowMap(false);
  }

  function changed() {
    renderList();
    onChange();
    if (state.showMap) scheduleMap();
  }

  // --- selection and styles ---------------------------------------------------------------------------

  function select(name, { add = false } = {}) {
    if (name === null) {
      state.selected = [];
    } else if (add) {
      state.selected = state.selected.includes(name)
        ? state.selected.filter((n) => n !== name) : [...state.selected, name];
    } else {
      state.selected = [name];
    }
    renderList();
    refreshMask();
    onSelect(state.selected.length ? (state.styles.get(state.selected[0]) ?? null) : null);
  }

  // --- the server -------------------------------------------------------------------------------------

  const imagePath = () => `/images/${encodeURIComponent(state.image.id)}/segmentations`;

  async function load(resource) {
    const wanted = ++ticket;
    state.segmentation = resource;
    const present = names();
    for (const name of [...state.styles.keys()]) if (!present.has(name)) state.styles.delete(name);
    state.selected = state.selected.filter((n) => present.has(n));
    const [labels, picture] = await Promise.all([
      api.fetchBlob(resource.labels_url).then(({ blob }) => blob.arrayBuffer())
        .then((buffer) => worker.ask({ type: 'load', buffer }, [buffer])),
      api.fetchBlob(resource.overlay_url).then(({ blob }) => createImageBitmap(blob)),
    ]);
    if (wanted !== ticket) return;
    state.labels = labels;
    pictures.overlay = picture;
    stage.dataset.regions = String(resource.regions.length);
    stage.dataset.segmentation = resource.id;
    changed();
    await refreshMask();
    onSelect(state.selected.length ? (state.styles.get(state.selected[0]) ?? null) : null);
  }

  /** Run server work one after the other, with the refusal shown in the notice. */
  function enqueue(what, work) {
    queue = queue.then(work).catch((err) => {
      notice.error(`${what}: ${err.message}`);
    }).finally(() => {
      container.classList.remove('is-busy');
    });
    container.classList.add('is-busy');
    return queue;
  }

  async function replayMerges() {
    let resource = state.segmentation;
    for (const group of state.merges) {
      const ids = group.map((name) => resource.regions.find((r) => r.name === name)?.id).filter((id) => id !== undefined);
      if (ids.length < 2) continue;
      resource = (await api.request('POST', `${imagePath()}/${encodeURIComponent(resource.id)}/merge`,
        { json: { regions: ids } })).body;
    }
    return resource;
  }

  function submitShapes() {
    return enqueue('The regions could not be drawn', async () => {
      const sent = [...state.shapes];
      try {
        let resource;
        if (!sent.length) {
          state.segmentation = null;
          state.mode = null;
          state.merges = [];
          clearDisplay();
          return;
        }
        if (state.mode === 'shapes' && state.segmentation) {
          resource = (await api.request('PUT', `${imagePath()}/${encodeURIComponent(state.segmentation.id)}`,
            { json: { shapes: sent } })).body;
        } else {
          resource = (await api.request('POST', imagePath(), { json: { shapes: sent } })).body;
          state.mode = 'shapes';
        }
        state.segmentation = resource;
        await load(await replayMerges());
      } catch (err) {
        // The refused shape is dropped so the list matches the server's map again.
        state.shapes = state.shapes.filter((shape) => !(sent.includes(shape) && state.pending.includes(shape)));
        throw err;
      } finally {
        state.pending = state.pending.filter((shape) => !sent.includes(shape));
        overlay.redraw();
      }
    });
  }

  function addShape(shape) {
    state.shapes.push(shape);
    state.pending.push(shape);
    overlay.redraw();
    submitShapes();
  }

  function autoSegment() {
    if (!state.image) return;
    const body = { method: method.value, granularity: Number(granularity.value) };
    enqueue('The photo could not be segmented', async () => {
      const resource = (await api.request('POST', imagePath(), { json: body })).body;
      state.mode = 'auto';
      state.shapes = [];
      state.merges = [];
      state.styles.clear();
      state.selected = [];
      await load(resource);
      notice.info(`The photo is divided into ${resource.regions.length} regions.`);
    });
  }

  function merge() {
    const chosen = [...state.selected];
    const ids = chosen.map(idOf).filter((id) => id !== undefined);
    if (ids.length < 2) return;
    enqueue('The regions could not be merged', async () => {
      const resource = (await api.request('POST', `${imagePath()}/${encodeURIComponent(state.segmentation.id)}/merge`,
        { json: { regions: ids } })).body;
      if (state.mode === 'shapes') state.merges.push(chosen);
      const survivor = resource.regions.find((r) => chosen.includes(r.name));
      state.selected = survivor ? [survivor.name] : [];
      await load(resource);
    });
  }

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

  function removeAll() {
    state.segmentation = null;
    state.mode = null;
    state.shapes = [];
    state.merges = [];
    state.draft = null;
    clearDisplay();
  }

  // --- the propagated map -----------------------------------------------------------------------------

  function setShowMap(on) {
    state.showMap = on;
    showMap.checked = on;
    if (on) scheduleMap();
    else {
      pictures.map = null;
      mapLegend.textContent = '';
      overlay.redraw();
    }
  }

  function scheduleMap() {
    window.clearTimeout(mapTimer);
    mapTimer = window.setTimeout(loadMap, STYLE_MAP_DEBOUNCE_MS);
  }

  async function loadMap() {
    const styles = stylesById();
    if (!state.segmentation || !Object.keys(styles).length || !state.showMap) return;
    const wanted = ++mapTicket;
    const param = mapParam.value;
    try {
      const { blob, response } = await api.requestBlob('POST', `/images/${encodeURIComponent(state.image.id)}/style-map`, {
        json: { ...baseStyle(), segmentation_id: state.segmentation.id, styles, param, max_size: 512 },
      });
      const bitmap = await createImageBitmap(blob);
      if (wanted !== mapTicket || !state.showMap) return;
      pictures.map = bitmap;
      const low = Number(response.headers.get('X-Range-Min'));
      const high = Number(response.headers.get('X-Range-Max'));
      const label = mapParam.selectedOptions[0]?.textContent ?? param;
      mapLegend.textContent = Number.isFinite(low) && Number.isFinite(high)
        ? `${label}: dark ${+low.toFixed(3)} to bright ${+high.toFixed(3)}.` : label;
      stage.dataset.styleMap = param;
      overlay.redraw();
    } catch (err) {
      if (wanted === mapTicket) notice.error(`The map of ${param} could not be shown: ${err.message}`);
    }
  }

  // --- tools ------------------------------------------------------------------------------------------

  function setTool(name) {
    state.tool = name;
    state.draft = null;
    for (const [tool, button] of toolButtons) button.setAttribute('aria-pressed', tool === name ? 'true' : 'false');
    toolHelp.textContent = TOOLS.find((t) => t.name === name).help;
    stage.dataset.regionTool = name;
    overlay.redraw();
    onToolChange(name);
  }

  function clampPoint(point) {
    const { width, height } = state.image;
    return [Math.min(width - 1, Math.max(0, point.x)), Math.min(height - 1, Math.max(0, point.y))];
  }

  function finishPolygon() {
    const draft = state.draft;
    state.draft = null;
    if (draft && draft.points.length >= 3) {
      addShape({ type: draft.type, points: draft.points, name: newName() });
    } else {
      overlay.redraw();
    }
  }

  function freehandShape(draft) {
    if (draft.type === 'lasso') {
      return draft.points.length >= 3 ? { type: 'lasso', points: draft.points, name: newName() } : null;
    }
    if (draft.type === 'eraser') return { type: 'eraser', points: draft.points, radius: draft.radius };
    const target = state.selected.length === 1 && state.mode === 'shapes' ? replayId(state.selected[0]) : null;
    return target === null
      ? { type: 'brush', points: draft.points, radius: draft.radius, name: newName() }
      : { type: 'brush', points: draft.points, radius: draft.radius, region: target };
  }

  const drawing = () => state.tool !== 'select' && Boolean(state.image);

  const pointerHandler = {
    active: () => drawing(),
    cursor(point) {
      if (!drawing()) {
        state.hover = null;
        return '';
      }
      state.hover = point;
      overlay.redraw();
      return 'crosshair';
    },
    down(point) {
      if (!drawing()) return false;
      if (state.mode === 'auto' && state.segmentation && !state.shapes.length && !state.draft) {
        notice.info('Drawn regions replace the automatic segmentation.');
        state.mode = null;
      }
      const at = clampPoint(point);
      if (state.tool === 'polygon') {
        const draft = state.draft ?? (state.draft = { type: 'polygon', points: [] });
        const px = overlay.pixelSize();
        const [fx, fy] = draft.points[0] ?? at;
        const [lx, ly] = draft.points[draft.points.length - 1] ?? [Infinity, Infinity];
        if (draft.points.length >= 3 && Math.hypot(at[0] - fx, at[1] - fy) <= CLOSE_DISTANCE * px) finishPolygon();
        else if (Math.hypot(at[0] - lx, at[1] - ly) <= MIN_STEP * px) finishPolygon(); // a double click
        else draft.points.push(at);
        return true;
      }
      state.draft = { type: state.tool, points: [at], radius: Number(brushSize.value) };
      return true;
    },
    move(point) {
      state.hover = point;
      const draft = state.draft;
      if (!draft || draft.type === 'polygon') return;
      const at = clampPoint(point);
      const [lx, ly] = draft.points[draft.points.length - 1];
      if (Math.hypot(at[0] - lx, at[1] - ly) >= MIN_STEP * overlay.pixelSize()) draft.points.push(at);
    },
    up(point, event, { cancelled }) {
      const draft = state.draft;
      if (!draft || draft.type === 'polygon') return;
      state.draft = null;
      const shape = cancelled ? null : freehandShape(draft);
      if (shape) addShape(shape);
    },
  };

  function tap(point, event) {
    if (state.tool !== 'select' || !state.labels) return false;
    const region = regionAt(point);
    select(region ? region.name : null, { add: Boolean(region) && (event.shiftKey || event.ctrlKey || event.metaKey) });
    return true;
  }

  const remove = combine([
    overlay.addLayer(drawLayer),
    overlay.addPointerHandler(pointerHandler),
    overlay.addTapHandler(tap),
    listen(granularity, 'input', () => {
      const text = Number(granularity.value).toFixed(2);
      granularityOut.textContent = text;
      granularity.setAttribute('aria-valuetext', text);
    }),
    listen(brushSize, 'input', () => {
      brushOut.textContent = `${brushSize.value} px`;
      brushSize.setAttribute('aria-valuetext', `${brushSize.value} px`);
    }),
    listen(segmentButton, 'click', autoSegment),
    ...[...toolButtons].map(([name, button]) => listen(button, 'click', () => setTool(name))),
    listen(undoButton, 'click', () => {
      state.shapes.pop();
      submitShapes();
    }),
    listen(mergeButton, 'click', merge),
    listen(clearButton, 'click', removeAll),
    listen(showRegions, 'change', () => {
      state.showRegions = showRegions.checked;
      overlay.redraw();
    }),
    listen(showMap, 'change', () => setShowMap(showMap.checked)),
    listen(mapParam, 'change', () => { if (state.showMap) scheduleMap(); }),
    listen(stage, 'keydown', (event) => {
      if (!state.draft || state.draft.type !== 'polygon') {
        if (event.key === 'Escape' && state.selected.length) select(null);
        return;
      }
      if (event.key === 'Enter') finishPolygon();
      else if (event.key === 'Escape') state.draft = null;
      else if (event.key === 'Backspace') state.draft.points.pop();
      else return;
      event.preventDefault();
      event.stopPropagation();
      overlay.redraw();
    }),
    listen(stage, 'pointerleave', () => {
      state.hover = null;
      overlay.redraw();
    }),
  ]);

  setTool('select');
  renderList();
  segmentButton.disabled = true;

  return {
    /** A new photo: every region, shape and style of the previous one is dropped. */
    setImage(image) {
      state.image = image ? { id: image.id, width: image.width, height: image.height } : null;
      segmentButton.disabled = !image;
      removeAll();
    },

    /** True while at least one region is selected: style edits then go to the selection. */
    hasSelection: () => state.selected.length > 0,

    /** Select one region by id (its style is then shown); false when there is no such region. */
    selectRegion(id) {
      const region = regionList().find((r) => r.id === id);
      if (!region) return false;
      select(region.name);
      return true;
    },

    /** Name of the region whose style is shown, or null. */
    selectedName: () => state.selected[0] ?? null,

    /**
     * Give every selected region a style (a preset and the values changed from it).
     *
     * @param {{preset: string, style: Record<string, number>}} entry
     */
    assign(entry) {
      if (!state.selected.length) return;
      for (const name of state.selected) state.styles.set(name, { preset: entry.preset, style: { ...entry.style } });
      changed();
    },

    /** The painting request's "regions", or null when no region has a style. */
    requestPart() {
      const styles = stylesById();
      if (!state.segmentation || !Object.keys(styles).length) return null;
      return { segmentation_id: state.segmentation.id, styles };
    },

    /** Regions for the Field panel: {segmentationId, regions: [{id, name, color}]} or null. */
    current() {
      return state.segmentation
        ? { segmentationId: state.segmentation.id, regions: regionList().map((r) => ({ ...r })) } : null;
    },

    setTool,

    destroy() {
      remove();
      listRemovers();
      worker.terminate();
      window.clearTimeout(mapTimer);
    },
  };
}
