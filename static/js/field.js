/**
 * The Field panel: design the tensor field that orients the strokes by placing design elements (wedge,
 * trisector, node, center, saddle, regular) on the photo, and see the resulting field over it.
 *
 * Plain canvas rather than Konva: the page already has one canvas viewer with its own zoom, pan and
 * screen-to-image function (geometry.js), and an overlay canvas drawn in the same image coordinates
 * (overlay.js). A handful of glyphs with two handles each is a few dozen lines of hit testing and drawing
 * on that overlay, whereas Konva would bring a second scene graph with its own transform to keep in step
 * with the viewer's, and a vendored library for every page load.
 *
 * Data first: `state.elements` is the design (image pixel coordinates, rotation in radians for the
 * drawing maths, radius in pixels, strength); `toJSON` turns it into what is sent as "elements", the
 * rotation in degrees like every angle of the API. Glyphs, handles, the list and the inspector are
 * drawn from it. The preview (POST /images/{id}/field-preview, debounced) follows every change.
 *
 * Every change of the design (elements placed, moved, edited, removed, cleared; zero-field regions) can be
 * undone: the design before it goes on `undoStack`. The preview marks the degenerate points the design
 * makes; the photo's own (hundreds on a photo) only on request. When the photo's own edges hold the
 * strokes (the design turns little of the picture), the panel says so and offers to switch the photo's
 * field off; the weight of the photo's field is a slider (the request's "image_weight").
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

export const KINDS = [
  { kind: 'wedge', label: 'Wedge', help: 'Lines fold around the point: index +½.' },
  { kind: 'trisector', label: 'Trisector', help: 'Three sectors meet at the point: index −½.' },
  { kind: 'node', label: 'Node', help: 'Lines radiate from the point.' },
  { kind: 'center', label: 'Center', help: 'Lines circle around the point.' },
  { kind: 'saddle', label: 'Saddle', help: 'Lines come in along one axis and leave along the other.' },
  { kind: 'regular', label: 'Regular', help: 'Parallel lines in one direction.' },
];
const KIND_COLORS = {
  wedge: '#ff6b6b', trisector: '#4dabf7', node: '#69db7c', center: '#ffd43b', saddle: '#da77f2', regular: '#ffa94d',
};
export const PREVIEW_DEBOUNCE_MS = 150;
const DEFAULT_RADIUS = 40;
const HIT = 10; // CSS pixels around a centre or a handle that catch the pointer
const HANDLE_MIN = 26; // CSS pixels: handles never sit closer than this to the centre
const WHOLE = '\u0000whole photo'; // the key of "zero field everywhere" while there are no regions
/** The server's default weight of the photo's own field (painter.studio.IMAGE_WEIGHT). */
export const IMAGE_WEIGHT = 0.5;
/** Below this fraction of the picture turned by the design, the photo's field is said to override it. */
const OVERRIDDEN = 0.2;
const UNDO_LIMIT = 100;

/**
 * The direction (radians) of an element's pattern at an offset (dx, dy) from its position.
 *
 * The patterns of Zhang et al.'s tensor field design: wedge θ = φ/2, trisector θ = −φ/2, node θ = φ,
 * center θ = φ + π/2, saddle θ = −φ, regular θ = 0, with φ the polar angle, turned rigidly by `rotation`.
 */
export function patternAngle(kind, dx, dy, rotation = 0) {
  const phi = Math.atan2(dy, dx) - rotation;
  const local = {
    wedge: phi / 2, trisector: -phi / 2, node: phi, center: phi + Math.PI / 2, saddle: -phi, regular: 0,
  }[kind];
  return local + rotation;
}

/** Short segments showing a pattern on a grid over [-1, 1]², as [[x1, y1, x2, y2], ...]. */
function patternSegments(kind, rotation = 0, grid = 5, length = 0.17) {
  const out = [];
  for (let i = 0; i < grid; i += 1) {
    for (let j = 0; j < grid; j += 1) {
      const x = -0.8 + (1.6 * i) / (grid - 1);
      const y = -0.8 + (1.6 * j) / (grid - 1);
      if (kind !== 'regular' && Math.hypot(x, y) < 0.2) continue;
      const t = patternAngle(kind, x, y, rotation);
      const cx = Math.cos(t) * length;
      const cy = Math.sin(t) * length;
      out.push([x - cx, y - cy, x + cx, y + cy]);
    }
  }
  return out;
}

/** A small SVG icon of a pattern (generated from the same directions the glyphs use). */
export function patternIcon(kind, size = 28) {
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', '-1 -1 2 2');
  svg.setAttribute('width', String(size));
  svg.setAttribute('height', String(size));
  svg.setAttribute('aria-hidden', 'true');
  svg.setAttribute('focusable', 'false');
  for (const [x1, y1, x2, y2] of patternSegments(kind)) {
    const line = document.createElementNS(ns, 'line');
    Object.entries({ x1, y1, x2, y2 }).forEach(([k, v]) => line.setAttribute(k, v.toFixed(3)));
    line.setAttribute('stroke', 'currentColor');
    line.setAttribute('stroke-width', '0.1');
    line.setAttribute('stroke-linecap', 'round');
    svg.append(line);
  }
  if (kind !== 'regular') {
    const dot = document.createElementNS(ns, 'circle');
    dot.setAttribute('r', '0.13');
    dot.setAttribute('fill', KIND_COLORS[kind]);
    svg.append(dot);
  }
  return svg;
}

const round2 = (v) => Math.round(v * 100) / 100;
const degrees = (radians) => Math.round(((radians * 180) / Math.PI) * 10) / 10;

/**
 * @param {HTMLElement} container the panel body; its contents are replaced
 * @param {{api: object, overlay: ReturnType<import('./overlay.js').createOverlay>, stage: HTMLCanvasElement,
 *          notice: ReturnType<import('./notice.js').createNotice>, onArm?: (kind: string|null) => void,
 *          onChange?: () => void}} options `onChange`: the elements or zero-field regions changed
 */
export function createField(container, { api, overlay, stage, notice, onArm = () => {}, onChange = () => {} }) {
  const state = {
    image: null,
    elements: [], // {id, kind, x, y, rotation, radius, strength}
    selected: null,
    armed: null,
    regions: null, // {segmentationId, regions: [{id, name, color}]} from the Regions panel
    zero: new Set(), // region names painted over the zero field instead of the image field
    showPreview: false, // turned on by the first element placed
    preview: null, // {img: HTMLImageElement, singularities, width, height}
    drag: null, // {mode: 'move'|'rotate'|'radius', id, dx, dy}
    editable: true, // false while a Regions drawing tool has the pointer
    used: true, // false while the chosen painter takes no field: nothing is drawn, placed or sent
    markSingular: true, // the design's degenerate points
    photoSingular: false, // the photo's own as well
    imageWeight: IMAGE_WEIGHT,
    undoStack: [], // earlier designs: {elements, zero}
    nextId: 1,
  };
  let timer = 0;
  let inflight = null;
  let previewTicket = 0;

  // --- markup -----------------------------------------------------------------------------------------

  const paletteButtons = new Map(KINDS.map(({ kind, label, help }) => [kind, el('button', {
    type: 'button', className: 'palette-button', dataset: { kind }, title: help, 'aria-pressed': 'false',
    'aria-label': `${label}: ${help} Place on the photo`,
  }, [patternIcon(kind), el('span', { textContent: label })])]));
  const placeHelp = el('p', { className: 'help', id: 'field-place-help', 'aria-live': 'polite',
    textContent: 'Choose an element, then click the photo to place it (from the keyboard it goes to the middle). Drag it to move; drag the round handle to turn it and the square one to change its radius; Delete removes it.' });
  const list = el('ul', { className: 'element-list', id: 'element-list', 'aria-label': 'Design elements' });
  const inputs = {
    x: el('input', { type: 'number', id: 'element-x', step: 1 }),
    y: el('input', { type: 'number', id: 'element-y', step: 1 }),
    rotation: el('input', { type: 'number', id: 'element-rotation', step: 5 }),
    radius: el('input', { type: 'number', id: 'element-radius', step: 1, min: 1 }),
    strength: el('input', { type: 'number', id: 'element-strength', step: 0.1, min: 0.01 }),
  };
  const removeButton = el('button', { type: 'button', className: 'button button-ghost', id: 'element-remove', textContent: 'Remove element' });
  const undoButton = el('button', { type: 'button', className: 'link-button', id: 'field-undo', textContent: 'Undo', disabled: true });
  const clearButton = el('button', { type: 'button', className: 'link-button', id: 'field-clear', textContent: 'Clear all', disabled: true });
  const overrideText = el('span', { id: 'field-override-text' });
  const overrideButton = el('button', {
    type: 'button', className: 'button button-secondary', id: 'field-override-switch',
    textContent: 'Use only the elements',
  });
  const overrideHint = el('div', { className: 'field-override', id: 'field-override', role: 'status', hidden: true }, [
    overrideText, overrideButton,
  ]);
  const weight = el('input', {
    type: 'range', id: 'field-image-weight', min: 0.05, max: 2, step: 0.05, value: IMAGE_WEIGHT,
    'aria-describedby': 'field-image-weight-help', 'aria-valuetext': `${IMAGE_WEIGHT} (default)`,
  });
  const weightOut = el('output', { for: 'field-image-weight', className: 'regions-out', textContent: '0.50' });
  const inspectorTitle = el('p', { className: 'element-title', id: 'element-title' });
  const inspector = el('fieldset', { className: 'element-inspector', id: 'element-inspector', hidden: true }, [
    el('legend', { className: 'visually-hidden', textContent: 'Selected element' }),
    inspectorTitle,
    el('div', { className: 'regions-grid' }, [
      el('label', { for: 'element-x', textContent: 'x (px)' }), inputs.x,
      el('label', { for: 'element-y', textContent: 'y (px)' }), inputs.y,
      el('label', { for: 'element-rotation', textContent: 'Rotation (°)' }), inputs.rotation,
      el('label', { for: 'element-radius', textContent: 'Radius (px)' }), inputs.radius,
      el('label', { for: 'element-strength', textContent: 'Strength' }), inputs.strength,
    ]),
    removeButton,
  ]);
  const showPreview = el('input', { type: 'checkbox', id: 'field-show-preview' });
  const markSingular = el('input', { type: 'checkbox', id: 'field-mark-singular', checked: true });
  const photoSingular = el('input', { type: 'checkbox', id: 'field-photo-singular' });
  const previewImage = el('img', { className: 'field-preview-thumb', id: 'field-preview-image', alt: 'Field preview', decoding: 'async' });
  const previewInfo = el('p', { className: 'help', id: 'field-preview-info', 'aria-live': 'polite' });
  const zeroList = el('div', { className: 'zero-list', id: 'field-zero-list', role: 'group', 'aria-label': 'Field per region' });

  container.replaceChildren(
    el('div', { className: 'palette', role: 'toolbar', 'aria-label': 'Design elements to place' }, [...paletteButtons.values()]),
    placeHelp,
    list,
    el('div', { className: 'regions-actions' }, [undoButton, clearButton]),
    inspector,
    overrideHint,
    el('div', { className: 'regions-grid' }, [
      el('label', { for: 'field-image-weight', textContent: 'Photo’s edges' }),
      el('span', { className: 'regions-range' }, [weight, weightOut]),
    ]),
    el('p', {
      className: 'help', id: 'field-image-weight-help',
      textContent: 'How strongly the photo’s own edges orient the strokes against the elements (an element '
        + 'counts 1 at its centre). Lower lets the elements reach further.',
    }),
    el('div', { className: 'regions-toggles' }, [
      el('label', { className: 'check' }, [showPreview, ' Show the field over the photo']),
      el('label', { className: 'check' }, [markSingular, ' Mark the design’s degenerate points']),
      el('label', { className: 'check' }, [photoSingular, ' Also the photo’s own']),
    ]),
    el('figure', { className: 'field-preview' }, [previewImage, el('figcaption', {}, [previewInfo])]),
    el('h3', { className: 'subhead', textContent: 'Field per region' }),
    zeroList,
  );

  // --- data -------------------------------------------------------------------------------------------

  const selectedElement = () => state.elements.find((e) => e.id === state.selected) ?? null;

  const snapshot = () => ({ elements: state.elements.map((e) => ({ ...e })), zero: new Set(state.zero) });

  /** Keep the design as it is now (or `before`), to come back to with Undo (before a change). */
  function remember(before = snapshot()) {
    state.undoStack.push(before);
    if (state.undoStack.length > UNDO_LIMIT) state.undoStack.shift();
  }

  function undo() {
    const before = state.undoStack.pop();
    if (!before) return;
    state.elements = before.elements;
    state.zero = before.zero;
    if (!state.elements.some((e) => e.id === state.selected)) state.selected = null;
    state.drag = null;
    renderZero();
    changed();
  }

  function clearAll() {
    if (!state.elements.length) return;
    remember();
    const count = state.elements.length;
    state.elements = [];
    state.selected = null;
    notice.info(`${count} ${count === 1 ? 'element was' : 'elements were'} removed; Undo brings them back.`);
    changed();
  }

  /** Whether every region (or the whole photo) starts from the zero field: only the elements orient. */
  function photoFieldOff() {
    const names = state.regions ? state.regions.regions.map((r) => r.name) : [WHOLE];
    return names.every((name) => state.zero.has(name));
  }

  /** The one-click switch: the photo's field off everywhere, or back on everywhere. */
  function togglePhotoField() {
    remember();
    const names = state.regions ? state.regions.regions.map((r) => r.name) : [WHOLE];
    if (photoFieldOff()) state.zero.clear();
    else names.forEach((name) => state.zero.add(name));
    renderZero();
    changed();
  }

  /** The hint saying that the photo's own edges hold the strokes, from the last preview. */
  function renderOverride() {
    const changedPart = state.preview?.changed;
    const off = photoFieldOff();
    const show = state.used && state.elements.length > 0 && typeof changedPart === 'number'
      && (off || changedPart < OVERRIDDEN);
    overrideHint.hidden = !show;
    if (!show) return;
    const percent = Math.round(changedPart * 100);
    overrideText.textContent = off
      ? 'Only the elements orient the strokes now; the photo’s own edges are off.'
      : `The photo’s own edges hold the strokes: the elements turn only ${percent} % of the picture, `
        + 'so they barely change the painting.';
    overrideButton.textContent = off ? 'Bring the photo’s edges back' : 'Use only the elements';
  }
  function toJSON(element) {
    return {
      kind: element.kind, x: round2(element.x), y: round2(element.y),
      rotation: Math.round(((element.rotation * 180) / Math.PI) * 1e3) / 1e3, // degrees on the wire
      radius: round2(element.radius), strength: round2(element.strength),
    };
  }

  /** Without regions the whole photo is region 0 (the server's rule), kept under the name WHOLE. */
  function zeroIds() {
    if (!state.regions) return state.zero.has(WHOLE) ? [0] : [];
    return state.regions.regions.filter((r) => state.zero.has(r.name)).map((r) => r.id);
  }

  function clampToImage(element) {
    const { width, height } = state.image;
    element.x = Math.min(width - 1, Math.max(0, element.x));
    element.y = Math.min(height - 1, Math.max(0, element.y));
  }

  function place(kind, point) {
    remember();
    const element = {
      id: state.nextId, kind, x: point.x, y: point.y, rotation: 0, radius: DEFAULT_RADIUS, strength: 1,
    };
    state.nextId += 1;
    clampToImage(element);
    state.elements.push(element);
    state.selected = element.id;
    if (state.elements.length === 1 && !state.showPreview) {
      state.showPreview = true;
      showPreview.checked = true;
    }
    return element;
  }

  function arm(kind) {
    state.armed = kind;
    for (const [k, button] of paletteButtons) button.setAttribute('aria-pressed', k === kind ? 'true' : 'false');
    stage.dataset.fieldArmed = kind ?? '';
    onArm(kind);
  }

  function removeSelected() {
    const element = selectedElement();
    if (!element) return;
    remember();
    state.elements = state.elements.filter((e) => e !== element);
    state.selected = null;
    notice.info(`The ${element.kind} element was removed.`);
    changed();
  }

  // --- drawing ----------------------------------------------------------------------------------------

  function handles(element, px) {
    const reach = Math.max(element.radius, HANDLE_MIN * px);
    return {
      rotate: { x: element.x + Math.cos(element.rotation) * reach, y: element.y + Math.sin(element.rotation) * reach },
      radius: {
        x: element.x + Math.cos(element.rotation + Math.PI / 2) * reach,
        y: element.y + Math.sin(element.rotation + Math.PI / 2) * reach,
      },
    };
  }

  function drawGlyph(ctx, element, px) {
    const selected = element.id === state.selected;
    const color = KIND_COLORS[element.kind];
    ctx.save();
    ctx.beginPath();
    ctx.arc(element.x, element.y, element.radius, 0, Math.PI * 2);
    ctx.setLineDash([4 * px, 4 * px]);
    ctx.lineWidth = (selected ? 2 : 1.2) * px;
    ctx.strokeStyle = selected ? '#ffffff' : 'rgba(255, 255, 255, 0.7)';
    ctx.stroke();
    ctx.setLineDash([]);
    const span = Math.max(element.radius, 14 * px);
    ctx.lineCap = 'round';
    for (const [color2, width] of [['rgba(0, 0, 0, 0.6)', 3.5], [color, 1.8]]) {
      ctx.strokeStyle = color2;
      ctx.lineWidth = width * px;
      ctx.beginPath();
      for (const [x1, y1, x2, y2] of patternSegments(element.kind, element.rotation)) {
        ctx.moveTo(element.x + x1 * span, element.y + y1 * span);
        ctx.lineTo(element.x + x2 * span, element.y + y2 * span);
      }
      ctx.stroke();
    }
    ctx.beginPath();
    ctx.arc(element.x, element.y, 5 * px, 0, Math.PI * 2);
    ctx.fillStyle = color;
    ctx.fill();
    ctx.lineWidth = 1.5 * px;
    ctx.strokeStyle = '#000';
    ctx.stroke();
    if (selected) {
      const h = handles(element, px);
      ctx.beginPath();
      ctx.moveTo(element.x, element.y);
      ctx.lineTo(h.rotate.x, h.rotate.y);
      ctx.strokeStyle = '#fff';
      ctx.lineWidth = 1.5 * px;
      ctx.stroke();
      ctx.beginPath();
      ctx.arc(h.rotate.x, h.rotate.y, 6 * px, 0, Math.PI * 2);
      ctx.fillStyle = '#fff';
      ctx.fill();
      ctx.strokeStyle = '#000';
      ctx.stroke();
      ctx.fillStyle = '#fff';
      ctx.fillRect(h.radius.x - 5 * px, h.radius.y - 5 * px, 10 * px, 10 * px);
      ctx.strokeRect(h.radius.x - 5 * px, h.radius.y - 5 * px, 10 * px, 10 * px);
    }
    ctx.restore();
  }

  function drawSingularity(ctx, s, px) {
    const r = 4.5 * px;
    ctx.save();
    ctx.lineWidth = 2 * px;
    ctx.strokeStyle = s.kind === 'trisector' ? '#4dabf7' : '#ff6b6b';
    ctx.beginPath();
    if (s.kind === 'trisector') {
      for (let k = 0; k < 3; k += 1) {
        const a = -Math.PI / 2 + (k * 2 * Math.PI) / 3;
        ctx.moveTo(s.x, s.y);
        ctx.lineTo(s.x + Math.cos(a) * r * 1.4, s.y + Math.sin(a) * r * 1.4);
      }
    } else {
      ctx.moveTo(s.x, s.y - r * 1.3);
      ctx.lineTo(s.x + r * 1.2, s.y + r);
      ctx.lineTo(s.x - r * 1.2, s.y + r);
      ctx.closePath();
    }
    ctx.stroke();
    ctx.restore();
  }

  function drawLayer(ctx, { scale, image }) {
    if (!state.used) return;
    const px = 1 / scale;
    if (state.showPreview && state.preview) {
      ctx.globalAlpha = 0.9;
      ctx.drawImage(state.preview.img, 0, 0, image.width, image.height);
      ctx.globalAlpha = 1;
      for (const s of state.preview.singularities) {
        const shown = s.source === 'photo' ? state.photoSingular : state.markSingular;
        if (shown) drawSingularity(ctx, s, px);
      }
    }
    for (const element of state.elements) drawGlyph(ctx, element, px);
  }

  // --- list and inspector -----------------------------------------------------------------------------

  let listRemovers = () => {};
  function renderList() {
    listRemovers();
    const removers = [];
    list.replaceChildren(...state.elements.map((element) => {
      const label = KINDS.find((k) => k.kind === element.kind).label;
      const button = el('button', {
        type: 'button', className: 'element-button', 'aria-pressed': element.id === state.selected ? 'true' : 'false',
        dataset: { id: String(element.id) },
      }, [patternIcon(element.kind, 20), el('span', {
        textContent: `${label} at ${Math.round(element.x)}, ${Math.round(element.y)}`,
      })]);
      removers.push(listen(button, 'click', () => {
        state.selected = element.id;
        render();
      }));
      return el('li', {}, [button]);
    }));
    listRemovers = combine(removers);
  }

  function renderInspector() {
    const element = selectedElement();
    inspector.hidden = !element;
    if (!element) return;
    inspectorTitle.textContent = `${KINDS.find((k) => k.kind === element.kind).label} element`;
    const shown = {
      x: round2(element.x), y: round2(element.y), rotation: degrees(element.rotation),
      radius: round2(element.radius), strength: round2(element.strength),
    };
    for (const [name, input] of Object.entries(inputs)) {
      if (document.activeElement !== input) input.value = String(shown[name]);
    }
  }

  let zeroRemovers = () => {};
  function renderZero() {
    zeroRemovers();
    zeroRemovers = () => {};
    const removers = [];
    const regions = state.regions?.regions ?? [{ id: 0, name: WHOLE }];
    zeroList.replaceChildren(...regions.map((region) => {
      const input = el('input', { type: 'checkbox', checked: state.zero.has(region.name), dataset: { region: String(region.id) } });
      removers.push(listen(input, 'change', () => {
        remember();
        if (input.checked) state.zero.add(region.name);
        else state.zero.delete(region.name);
        changed();
      }));
      const where = region.name === WHOLE ? 'the whole photo' : region.name;
      return el('label', { className: 'check' }, [input, ` Zero field in ${where}`]);
    }), el('p', { className: 'help', textContent: 'Checked: only the elements orient the strokes there, not the photo’s own edges. Divide the photo into regions to choose per region.' }));
    zeroRemovers = combine(removers);
  }

  function render() {
    renderList();
    renderInspector();
    undoButton.disabled = !state.undoStack.length;
    clearButton.disabled = !state.elements.length;
    renderOverride();
    stage.dataset.fieldElements = String(state.elements.length);
    overlay.redraw();
  }

  function changed() {
    render();
    schedulePreview();
    onChange();
  }

  // --- the preview ------------------------------------------------------------------------------------

  function schedulePreview() {
    window.clearTimeout(timer);
    if (!state.image || !state.showPreview || !state.used) return;
    timer = window.setTimeout(loadPreview, PREVIEW_DEBOUNCE_MS);
  }

  async function loadPreview() {
    if (!state.image) return;
    inflight?.abort();
    const controller = new AbortController();
    inflight = controller;
    const wanted = ++previewTicket;
    const body = { elements: state.elements.map(toJSON), max_size: 512 };
    if (state.regions) body.segmentation_id = state.regions.segmentationId;
    const zero = zeroIds();
    if (zero.length) body.zero_field_regions = zero;
    if (state.imageWeight !== IMAGE_WEIGHT) body.image_weight = state.imageWeight;
    previewInfo.textContent = 'Computing the field…';
    try {
      const answer = (await api.request('POST', `/images/${encodeURIComponent(state.image.id)}/field-preview`,
        { json: body, signal: controller.signal })).body;
      const img = new Image();
      img.src = answer.preview_url;
      await img.decode();
      if (wanted !== previewTicket) return;
      const singularities = Array.isArray(answer.singularities) ? answer.singularities : [];
      state.preview = {
        img, singularities, width: answer.width, height: answer.height,
        changed: typeof answer.changed === 'number' ? answer.changed : null,
      };
      previewImage.src = answer.preview_url;
      previewInfo.classList.remove('is-error');
      const ours = singularities.filter((s) => s.source !== 'photo');
      const photos = singularities.length - ours.length;
      const wedges = ours.filter((s) => s.kind === 'wedge').length;
      const trisectors = ours.filter((s) => s.kind === 'trisector').length;
      previewInfo.textContent = `The design makes ${ours.length} degenerate ${ours.length === 1 ? 'point' : 'points'}`
        + ` (${wedges} wedge, ${trisectors} trisector): ▲ wedge, Y trisector.`
        + (photos ? ` The photo’s own field has ${photos} more${state.photoSingular ? '' : ' (not marked)'}.` : '');
      stage.dataset.fieldSingular = String(ours.length);
      renderOverride();
      overlay.redraw();
    } catch (err) {
      if (err.name === 'AbortError' || wanted !== previewTicket) return;
      // Shown by the preview itself; in the notice only when no error about the painting is there (minor).
      const message = `The field preview could not be made: ${err.message}`;
      previewInfo.classList.add('is-error');
      previewInfo.textContent = message;
      notice.error(message, { minor: true });
    } finally {
      if (inflight === controller) inflight = null;
    }
  }

  // --- pointer ----------------------------------------------------------------------------------------

  let dragBefore = null; // the design when a drag of an existing element began

  function hit(point) {
    const px = overlay.pixelSize();
    const near = (p) => Math.hypot(point.x - p.x, point.y - p.y) <= HIT * px;
    const current = selectedElement();
    if (current) {
      const h = handles(current, px);
      if (near(h.rotate)) return { mode: 'rotate', element: current };
      if (near(h.radius)) return { mode: 'radius', element: current };
    }
    let best = null;
    for (const element of state.elements) {
      const d = Math.hypot(point.x - element.x, point.y - element.y);
      if (d <= Math.max(HIT * px, 12 * px) && (!best || d < best.d)) best = { d, element };
    }
    return best ? { mode: 'move', element: best.element } : null;
  }

  const pointerHandler = {
    active: () => Boolean(state.drag),
    cursor(point) {
      if (!state.image || !state.editable || !state.used) return '';
      if (state.armed) return 'copy';
      const found = hit(point);
      if (!found) return '';
      return found.mode === 'move' ? 'move' : found.mode === 'rotate' ? 'alias' : 'nwse-resize';
    },
    down(point, event) {
      if (!state.image || !state.editable || !state.used) return false;
      if (state.armed) {
        const element = place(state.armed, point);
        if (!event.shiftKey) arm(null);
        state.drag = { mode: 'move', id: element.id, dx: 0, dy: 0 };
        render();
        return true;
      }
      const found = hit(point);
      if (!found) return false;
      dragBefore = snapshot(); // a drag is one change, kept once the element really moves
      state.selected = found.element.id;
      state.drag = { mode: found.mode, id: found.element.id, dx: found.element.x - point.x, dy: found.element.y - point.y };
      render();
      return true;
    },
    move(point) {
      const element = state.drag && state.elements.find((e) => e.id === state.drag.id);
      if (!element) return;
      if (dragBefore) {
        remember(dragBefore);
        dragBefore = null;
      }
      if (state.drag.mode === 'move') {
        element.x = point.x + state.drag.dx;
        element.y = point.y + state.drag.dy;
        clampToImage(element);
      } else if (state.drag.mode === 'rotate') {
        element.rotation = Math.atan2(point.y - element.y, point.x - element.x);
      } else {
        element.radius = Math.max(2, Math.hypot(point.x - element.x, point.y - element.y));
      }
      changed();
    },
    up() {
      dragBefore = null;
      if (!state.drag) return;
      state.drag = null;
      changed();
    },
  };

  function tap() {
    if (state.used && state.selected !== null) {
      state.selected = null;
      render();
    }
    return false; // the Regions panel may still select a region
  }

  let editing = false; // the inspector's edit in progress is one change until its input loses the focus
  function fromInput(name) {
    const element = selectedElement();
    const value = inputs[name].valueAsNumber;
    if (!element || !Number.isFinite(value)) return;
    if (!editing) {
      remember();
      editing = true;
    }
    if (name === 'rotation') element.rotation = (value * Math.PI) / 180;
    else if (name === 'radius' || name === 'strength') {
      if (value <= 0) return;
      element[name] = value;
    } else {
      element[name] = value;
      clampToImage(element);
    }
    changed();
  }

  const remove = combine([
    overlay.addLayer(drawLayer),
    overlay.addPointerHandler(pointerHandler),
    overlay.addTapHandler(tap),
    ...[...paletteButtons].map(([kind, button]) => listen(button, 'click', (event) => {
      if (!state.image) {
        notice.info('Choose a photo first, then place elements on it.');
        return;
      }
      if (event.detail === 0) {
        // From the keyboard: place it in the middle of the photo, ready for the inspector's inputs.
        arm(null);
        const element = place(kind, { x: state.image.width / 2, y: state.image.height / 2 });
        changed();
        notice.info(`A ${element.kind} element was placed in the middle of the photo.`);
        inputs.x.focus();
        return;
      }
      arm(state.armed === kind ? null : kind);
    })),
    ...Object.keys(inputs).map((name) => listen(inputs[name], 'input', () => fromInput(name))),
    ...Object.keys(inputs).map((name) => listen(inputs[name], 'change', renderInspector)),
    ...Object.keys(inputs).map((name) => listen(inputs[name], 'blur', () => { editing = false; })),
    listen(undoButton, 'click', undo),
    listen(clearButton, 'click', clearAll),
    listen(overrideButton, 'click', togglePhotoField),
    listen(weight, 'input', () => {
      state.imageWeight = Number(weight.value);
      const text = state.imageWeight.toFixed(2);
      weightOut.textContent = text;
      weight.setAttribute('aria-valuetext', state.imageWeight === IMAGE_WEIGHT ? `${text} (default)` : text);
      schedulePreview();
    }),
    listen(photoSingular, 'change', () => {
      state.photoSingular = photoSingular.checked;
      overlay.redraw();
    }),
    listen(removeButton, 'click', () => {
      removeSelected();
      stage.focus();
    }),
    listen(showPreview, 'change', () => {
      state.showPreview = showPreview.checked;
      if (state.showPreview) schedulePreview();
      overlay.redraw();
    }),
    listen(markSingular, 'change', () => {
      state.markSingular = markSingular.checked;
      overlay.redraw();
    }),
    listen(stage, 'keydown', (event) => {
      if (event.defaultPrevented || !state.used) return;
      if ((event.key === 'z' || event.key === 'Z') && (event.ctrlKey || event.metaKey) && state.undoStack.length) {
        event.preventDefault();
        undo();
      } else if ((event.key === 'Delete' || event.key === 'Backspace') && selectedElement()) {
        event.preventDefault();
        removeSelected();
      } else if (event.key === 'Escape' && state.armed) {
        arm(null);
      }
    }),
  ]);

  renderZero();
  render();

  return {
    /** A new photo: the design of the previous one is dropped and the image's own field is previewed. */
    setImage(image) {
      // A preview of the previous photo still on its way is dropped.
      window.clearTimeout(timer);
      inflight?.abort();
      previewTicket += 1;
      state.image = image ? { id: image.id, width: image.width, height: image.height } : null;
      state.elements = [];
      state.undoStack = [];
      state.selected = null;
      state.preview = null;
      previewImage.removeAttribute('src');
      previewInfo.textContent = '';
      previewInfo.classList.remove('is-error');
      arm(null);
      changed();
    },

    /** The Regions panel's current regions ({segmentationId, regions}) or null. */
    setRegions(regions) {
      const same = regions && state.regions && regions.segmentationId === state.regions.segmentationId
        && regions.regions.length === state.regions.regions.length
        && regions.regions.every((r, i) => r.name === state.regions.regions[i].name && r.id === state.regions.regions[i].id);
      if (same) return;
      state.regions = regions;
      const present = new Set((regions?.regions ?? [{ name: WHOLE }]).map((r) => r.name));
      for (const name of [...state.zero]) if (!present.has(name)) state.zero.delete(name);
      renderZero();
      schedulePreview();
    },

    disarm: () => arm(null),

    /** Whether clicks on the photo may place, move and turn elements (not while a region tool draws). */
    setEditable(on) {
      state.editable = on;
      if (!on) arm(null);
    },

    /**
     * Whether the chosen painter takes the field. While it does not, the elements are neither drawn nor
     * placed nor sent, and they are kept for painters that do.
     */
    setUsed(on) {
      if (state.used === on) return;
      state.used = on;
      if (!on) {
        arm(null);
        state.drag = null;
        inflight?.abort();
      } else {
        schedulePreview();
      }
      overlay.redraw();
    },

    /**
     * The design as a project saves it (project.js): the elements (the request's JSON form) and the names of
     * the zero-field regions (the whole photo's key without regions).
     */
    snapshot() {
      return { elements: state.elements.map(toJSON), zero: [...state.zero].sort() };
    },

    /** Put a saved design back (a reload, undo / redo): the inverse of `snapshot`. */
    restore({ elements = [], zero = [] } = {}) {
      state.elements = elements.map((e) => ({
        id: state.nextId++, kind: e.kind, x: e.x, y: e.y, rotation: ((e.rotation ?? 0) * Math.PI) / 180,
        radius: e.radius ?? DEFAULT_RADIUS, strength: e.strength ?? 1,
      }));
      if (!state.elements.some((e) => e.id === state.selected)) state.selected = null;
      state.zero = new Set(zero);
      if (state.elements.length && !state.showPreview) {
        state.showPreview = true;
        showPreview.checked = true;
      }
      renderZero();
      changed();
    },

    /** The painting request's "elements" and "zero_field_regions" ({} when the design is empty or unused). */
    requestPart() {
      const part = {};
      if (!state.used) return part;
      if (state.elements.length) part.elements = state.elements.map(toJSON);
      const zero = zeroIds();
      if (zero.length) part.zero_field_regions = zero;
      if (part.elements && state.imageWeight !== IMAGE_WEIGHT) part.image_weight = state.imageWeight;
      return part;
    },

    destroy() {
      remove();
      listRemovers();
      zeroRemovers();
      window.clearTimeout(timer);
      inflight?.abort();
    },
  };
}
