/**
 * The Detail / Density panel: paint a per-pixel map in [0, 1] over the photo with a soft round brush, for a
 * painter that takes the `weights` option (how much detail each pixel asks for: the relaxation painter) or
 * `density` (where the dots crowd: stippling). One implementation for every such option (`MAPS`); the
 * chosen painter's registry `options` pick which one the panel paints, and Paint sends it as
 * `{"<option>": {"base", "strokes": [{points, radius, value}]}}` in the photo's pixels
 * (server/paintings/painted.py).
 *
 * The overlay shows the map as a tint where the value is low, computed as the server rasterises it
 * (painter/regions/painted.py: full value within radius - f/2 of the stroke, a smooth step out to
 * radius + f/2, f = max(1, radius / 2); later strokes on top), at a preview resolution.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

/** The painted options, as the registry names them, and how the panel speaks of them. */
export const MAPS = {
  weights: {
    title: 'Detail', low: 'Less detail', high: 'More detail', verb: 'Paint detail',
    help: 'Paint where the painting may be looser (low) or must follow the photo closely (high). '
      + 'Unpainted pixels take the value “Elsewhere”. The tint shows where detail is attenuated.',
  },
  density: {
    title: 'Density', low: 'Fewer dots', high: 'More dots', verb: 'Paint density',
    help: 'Paint where the dots crowd (high) or thin out (low), in place of the photo’s darkness. '
      + 'Unpainted pixels take the value “Elsewhere”. The tint shows where the density is low.',
  },
};
const PREVIEW = 384; // longest side of the overlay's map, in pixels
const MIN_STEP = 2; // CSS pixels between recorded points
const TINT = [20, 60, 200]; // the colour of low values
const TINT_ALPHA = 0.6;

/** The painted option a painter takes (the first of MAPS in its registry `options`), or null. */
export function paintedOption(painter) {
  return Object.keys(MAPS).find((name) => (painter?.options ?? []).includes(name)) ?? null;
}

/**
 * Rasterise strokes as the server does, into `out` (a Float32Array of `width * height`), for an image of
 * `imageWidth` x `imageHeight` pixels.
 */
export function rasterise(out, width, height, imageWidth, imageHeight, strokes, base) {
  out.fill(base);
  const fx = width / imageWidth;
  const fy = height / imageHeight;
  const scale = Math.sqrt(fx * fy);
  const cover = new Float32Array(width * height);
  for (const stroke of strokes) {
    const pts = stroke.points.map(([x, y]) => [(x + 0.5) * fx - 0.5, (y + 0.5) * fy - 0.5]);
    const r = stroke.radius * scale;
    const feather = Math.max(1, 0.5 * r);
    const reach = r + 0.5 * feather;
    let bx0 = width;
    let bx1 = -1;
    let by0 = height;
    let by1 = -1;
    const segments = pts.length > 1 ? pts.length - 1 : 1;
    for (let s = 0; s < segments; s += 1) {
      const [ax, ay] = pts[s];
      const [cx, cy] = pts.length > 1 ? pts[s + 1] : pts[s];
      const x0 = Math.max(Math.floor(Math.min(ax, cx) - reach), 0);
      const x1 = Math.min(Math.ceil(Math.max(ax, cx) + reach), width - 1);
      const y0 = Math.max(Math.floor(Math.min(ay, cy) - reach), 0);
      const y1 = Math.min(Math.ceil(Math.max(ay, cy) + reach), height - 1);
      bx0 = Math.min(bx0, x0); bx1 = Math.max(bx1, x1); by0 = Math.min(by0, y0); by1 = Math.max(by1, y1);
      const dx = cx - ax;
      const dy = cy - ay;
      const length2 = dx * dx + dy * dy;
      for (let y = y0; y <= y1; y += 1) {
        for (let x = x0; x <= x1; x += 1) {
          const px = x - ax;
          const py = y - ay;
          const t = length2 > 0 ? Math.min(Math.max((px * dx + py * dy) / length2, 0), 1) : 0;
          const d = Math.hypot(px - t * dx, py - t * dy);
          let c = Math.min(Math.max((reach - d) / feather, 0), 1);
          c = c * c * (3 - 2 * c);
          const i = y * width + x;
          if (c > cover[i]) cover[i] = c;
        }
      }
    }
    for (let y = by0; y <= by1; y += 1) {
      for (let x = bx0; x <= bx1; x += 1) {
        const i = y * width + x;
        if (cover[i] > 0) {
          out[i] += cover[i] * (stroke.value - out[i]);
          cover[i] = 0;
        }
      }
    }
  }
  return out;
}

function range(id, { min, max, step, value, text }) {
  return el('input', { type: 'range', id, min, max, step, value, 'aria-valuetext': text(value) });
}

/**
 * @param {HTMLElement} container the panel body; its contents are replaced
 * @param {{overlay: ReturnType<import('./overlay.js').createOverlay>, stage: HTMLCanvasElement,
 *          title: HTMLElement, onArm?: (on: boolean) => void, onChange?: () => void}} options
 *   `title` is the card's heading (Detail or Density); `onArm` is told when the brush is armed or put
 *   down (the other drawing tools step aside); `onChange` when the map changes.
 */
export function createPainted(container, { overlay, stage, title, onArm = () => {}, onChange = () => {} }) {
  const state = {
    image: null, // {width, height}
    option: null, // the painted option of the chosen painter, or null
    maps: new Map(), // option -> {base, strokes}: each option's map is kept across painter changes
    armed: false,
    draft: null, // the stroke being painted
    hover: null,
  };
  const pct = (v) => `${Math.round(Number(v) * 100)} %`;
  const ui = {
    intro: el('p', { className: 'help', id: 'painted-help' }),
    arm: el('button', {
      type: 'button', className: 'tool-button', id: 'painted-arm', 'aria-pressed': 'false', textContent: 'Paint',
    }),
    size: range('painted-size', { min: 1, max: 150, step: 1, value: 16, text: (v) => `${v} px` }),
    sizeOut: el('output', { for: 'painted-size', className: 'regions-out', textContent: '16 px' }),
    value: range('painted-value', { min: 0, max: 1, step: 0.05, value: 0, text: pct }),
    valueOut: el('output', { for: 'painted-value', className: 'regions-out', textContent: '0 %' }),
    low: el('span', { className: 'help', id: 'painted-low' }),
    high: el('span', { className: 'help', id: 'painted-high' }),
    base: range('painted-base', { min: 0, max: 1, step: 0.05, value: 1, text: pct }),
    baseOut: el('output', { for: 'painted-base', className: 'regions-out', textContent: '100 %' }),
    show: el('input', { type: 'checkbox', id: 'painted-show', checked: true }),
    undo: el('button', { type: 'button', className: 'link-button', id: 'painted-undo', textContent: 'Undo stroke' }),
    clear: el('button', { type: 'button', className: 'link-button', id: 'painted-clear', textContent: 'Clear' }),
    summary: el('p', { className: 'hint', id: 'painted-summary', 'aria-live': 'polite' }),
  };
  container.replaceChildren(
    ui.intro,
    el('div', { className: 'tool-row', role: 'toolbar', 'aria-label': 'Brush' }, [ui.arm]),
    el('div', { className: 'regions-grid' }, [
      el('label', { for: 'painted-size', textContent: 'Brush' }),
      el('span', { className: 'regions-range' }, [ui.size, ui.sizeOut]),
      el('label', { for: 'painted-value', textContent: 'Value' }),
      el('span', { className: 'regions-range' }, [ui.value, ui.valueOut]),
      el('span'), el('span', { className: 'painted-scale' }, [ui.low, ' ↔ ', ui.high]),
      el('label', { for: 'painted-base', textContent: 'Elsewhere' }),
      el('span', { className: 'regions-range' }, [ui.base, ui.baseOut]),
    ]),
    el('div', { className: 'regions-actions' }, [ui.undo, ui.clear]),
    el('label', { className: 'check' }, [ui.show, ' Show the map']),
    ui.summary,
  );

  // The overlay's picture of the map, recomputed when the map changes.
  const picture = { canvas: document.createElement('canvas'), stale: true, values: null };

  const current = () => (state.option ? state.maps.get(state.option) : null);

  function mapOf(option) {
    if (!state.maps.has(option)) state.maps.set(option, { base: 1, strokes: [] });
    return state.maps.get(option);
  }

  function render() {
    const map = current();
    const words = state.option ? MAPS[state.option] : MAPS.weights;
    title.textContent = words.title;
    ui.intro.textContent = words.help;
    ui.low.textContent = words.low;
    ui.high.textContent = words.high;
    ui.arm.textContent = state.armed ? 'Stop painting' : words.verb;
    ui.arm.setAttribute('aria-pressed', state.armed ? 'true' : 'false');
    ui.arm.disabled = !state.image || !state.option;
    const count = map?.strokes.length ?? 0;
    ui.undo.disabled = count === 0;
    ui.clear.disabled = count === 0 && (map?.base ?? 1) === 1;
    if (map) {
      ui.base.value = String(map.base);
      ui.baseOut.textContent = pct(map.base);
      ui.base.setAttribute('aria-valuetext', pct(map.base));
    }
    ui.summary.textContent = !state.image ? 'Choose a photo first.'
      : count === 0 ? `Nothing painted: every pixel is at ${pct(map?.base ?? 1)}.`
        : `${count} ${count === 1 ? 'stroke' : 'strokes'} painted; elsewhere ${pct(map.base)}.`;
    stage.dataset.paintedStrokes = String(count);
  }

  function changed() {
    picture.stale = true;
    render();
    overlay.redraw();
    onChange();
  }

  function redrawPicture() {
    const map = current();
    const { width, height } = state.image;
    const k = Math.min(1, PREVIEW / Math.max(width, height));
    const w = Math.max(1, Math.round(width * k));
    const h = Math.max(1, Math.round(height * k));
    if (!picture.values || picture.values.length !== w * h) picture.values = new Float32Array(w * h);
    rasterise(picture.values, w, h, width, height, map.strokes, map.base);
    picture.canvas.width = w;
    picture.canvas.height = h;
    const ctx = picture.canvas.getContext('2d');
    const pixels = ctx.createImageData(w, h);
    for (let i = 0; i < w * h; i += 1) {
      pixels.data[4 * i] = TINT[0];
      pixels.data[4 * i + 1] = TINT[1];
      pixels.data[4 * i + 2] = TINT[2];
      pixels.data[4 * i + 3] = Math.round(255 * TINT_ALPHA * (1 - picture.values[i]));
    }
    ctx.putImageData(pixels, 0, 0);
    picture.stale = false;
  }

  function layer(ctx, { scale, image }) {
    const map = current();
    if (!map || !state.image) return;
    const px = 1 / scale;
    if (ui.show.checked) {
      if (picture.stale) redrawPicture();
      ctx.imageSmoothingEnabled = true;
      ctx.drawImage(picture.canvas, 0, 0, image.width, image.height);
    }
    if (state.draft) {
      const { points, radius } = state.draft;
      ctx.lineCap = 'round';
      ctx.lineJoin = 'round';
      ctx.lineWidth = Math.max(2 * radius, px);
      const v = state.draft.value;
      ctx.strokeStyle = `rgba(${TINT.join(', ')}, ${(TINT_ALPHA * (1 - v)).toFixed(3)})`;
      ctx.beginPath();
      const path = points.length === 1 ? [points[0], points[0]] : points;
      path.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
      ctx.stroke();
    }
    if (state.armed && state.hover) {
      ctx.beginPath();
      ctx.arc(state.hover.x, state.hover.y, Number(ui.size.value), 0, Math.PI * 2);
      ctx.lineWidth = 1.5 * px;
      ctx.strokeStyle = '#fff';
      ctx.stroke();
    }
  }

  function clampPoint(point) {
    const { width, height } = state.image;
    const clamp = (v, hi) => Math.round(Math.min(hi, Math.max(0, v)) * 10) / 10;
    return [clamp(point.x, width - 1), clamp(point.y, height - 1)];
  }

  function arm(on) {
    const next = Boolean(on) && Boolean(state.image) && Boolean(state.option);
    if (next === state.armed) return;
    state.armed = next;
    state.draft = null;
    stage.dataset.paintedTool = next ? 'brush' : '';
    render();
    overlay.redraw();
    onArm(next);
  }

  const pointerHandler = {
    active: () => state.armed,
    cursor(point) {
      if (!state.armed) return '';
      state.hover = point;
      overlay.redraw();
      return 'crosshair';
    },
    down(point) {
      if (!state.armed || !state.image) return false;
      state.draft = { points: [clampPoint(point)], radius: Number(ui.size.value), value: Number(ui.value.value) };
      return true;
    },
    move(point) {
      state.hover = point;
      const draft = state.draft;
      if (!draft) return;
      const at = clampPoint(point);
      const [lx, ly] = draft.points[draft.points.length - 1];
      if (Math.hypot(at[0] - lx, at[1] - ly) >= MIN_STEP * overlay.pixelSize()) draft.points.push(at);
    },
    up(point, event, { cancelled }) {
      const draft = state.draft;
      state.draft = null;
      if (!draft || cancelled || !state.option) return;
      mapOf(state.option).strokes.push(draft);
      changed();
    },
  };

  const removeLayer = overlay.addLayer(layer);
  const remove = combine([
    overlay.addPointerHandler(pointerHandler),
    listen(ui.arm, 'click', () => arm(!state.armed)),
    listen(ui.size, 'input', () => {
      ui.sizeOut.textContent = `${ui.size.value} px`;
      ui.size.setAttribute('aria-valuetext', `${ui.size.value} px`);
      overlay.redraw();
    }),
    listen(ui.value, 'input', () => {
      ui.valueOut.textContent = pct(ui.value.value);
      ui.value.setAttribute('aria-valuetext', pct(ui.value.value));
    }),
    listen(ui.base, 'input', () => {
      if (!state.option) return;
      mapOf(state.option).base = Number(ui.base.value);
      changed();
    }),
    listen(ui.show, 'change', () => overlay.redraw()),
    listen(ui.undo, 'click', () => {
      const map = current();
      if (!map?.strokes.length) return;
      map.strokes.pop();
      changed();
    }),
    listen(ui.clear, 'click', () => {
      if (!state.option) return;
      state.maps.set(state.option, { base: 1, strokes: [] });
      changed();
    }),
    listen(stage, 'keydown', (event) => {
      if (state.armed && event.key === 'Escape') {
        arm(false);
        event.preventDefault();
      }
    }),
  ]);

  render();

  return {
    /** A new photo: its maps start empty (they are in its pixels). */
    setImage(image) {
      state.image = image ? { width: image.width, height: image.height } : null;
      state.maps.clear();
      state.draft = null;
      if (!state.image) arm(false);
      changed();
    },

    /** The painted option of the chosen painter (`weights`, `density`), or null: the panel is unused. */
    setOption(option) {
      state.option = option && MAPS[option] ? option : null;
      if (state.option) mapOf(state.option);
      if (!state.option) arm(false);
      picture.stale = true;
      render();
      overlay.redraw();
    },

    /**
     * Show the maps an earlier painting of this photo was made with (its `parameters.weights` / `density`);
     * an option it had none for keeps what is painted now.
     */
    setValues(parameters) {
      for (const name of Object.keys(MAPS)) {
        const map = parameters?.[name];
        if (map && Array.isArray(map.strokes)) {
          state.maps.set(name, { base: Number(map.base ?? 1), strokes: map.strokes.map((s) => ({ ...s })) });
        }
      }
      changed();
    },

    /** Put the brush down (another drawing tool was chosen). */
    disarm: () => arm(false),

    /**
     * The request's part: `{<option>: {base, strokes}}` when something is painted (a stroke, or a base other
     * than 1), else `{}`.
     */
    requestPart() {
      const map = current();
      if (!map || (!map.strokes.length && map.base === 1)) return {};
      return {
        [state.option]: {
          base: map.base,
          strokes: map.strokes.map(({ points, radius, value }) => ({ points, radius, value })),
        },
      };
    },

    /** Point at the panel for a refused field (`weights...`, `density...`); false for another field. */
    flag(field) {
      if (!/^(weights|density)(\.|$)/.test(field ?? '')) return false;
      ui.arm.focus();
      return true;
    },

    destroy() {
      remove();
      removeLayer();
    },
  };
}
