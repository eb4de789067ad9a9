/**
 * The canvas viewer: the photo, optionally the painting over it behind a before/after split, with zoom
 * (wheel, keys, buttons) and pan (drag, arrow keys).
 *
 * Data first, drawing second: everything shown is in `state`; `draw()` replays it and nothing else
 * touches the canvas. Screen-to-image conversion lives in geometry.js (`screenToImage`).
 */

import { listen, combine } from './events.js';
import {
  clampView, eventPoint, fitView, panBy, scaleLimits, screenToImage, zoomAt,
} from './geometry.js';

const ZOOM_STEP = 1.25;
const PAN_STEP = 48;
const WHEEL_SENSITIVITY = 0.0015;

function wheelDelta(event, viewportHeight) {
  if (event.deltaMode === WheelEvent.DOM_DELTA_LINE) return event.deltaY * 16;
  if (event.deltaMode === WheelEvent.DOM_DELTA_PAGE) return event.deltaY * viewportHeight;
  return event.deltaY;
}

/**
 * @param {HTMLCanvasElement} canvas
 * @param {{onViewChange?: (view: {scale: number, offsetX: number, offsetY: number}) => void}} [options]
 */
export function createViewer(canvas, { onViewChange = () => {} } = {}) {
  const ctx = canvas.getContext('2d');
  const state = {
    photo: null, // HTMLImageElement
    painting: null, // HTMLImageElement, drawn at the photo's size right of the split
    split: 0.5, // fraction of the canvas width where the painting starts
    blend: 0, // how much of the photo shows through the painting, 0..1 (blend.js)
    view: { scale: 1, offsetX: 0, offsetY: 0 },
    fitted: true, // refit when the canvas is resized, until the person zooms or pans
    size: { width: canvas.clientWidth || 1, height: canvas.clientHeight || 1 },
    dpr: window.devicePixelRatio || 1,
  };
  let frame = 0;
  let drag = null;

  const imageSize = () => ({ width: state.photo.naturalWidth, height: state.photo.naturalHeight });

  function schedule() {
    if (!frame) frame = window.requestAnimationFrame(draw);
  }

  function setView(view, { fitted = false } = {}) {
    if (!state.photo) return;
    state.view = fitted ? view : clampView(view, imageSize(), state.size);
    state.fitted = fitted;
    onViewChange({ ...state.view });
    schedule();
  }

  function fit() {
    if (!state.photo) return;
    setView(fitView(imageSize(), state.size), { fitted: true });
  }

  function zoom(factor, anchor = { x: state.size.width / 2, y: state.size.height / 2 }) {
    if (!state.photo) return;
    setView(zoomAt(state.view, factor, anchor, scaleLimits(imageSize(), state.size)));
  }

  function describe() {
    if (!state.photo) return 'Canvas: no photo yet. Choose a photo or drop one here.';
    const { width, height } = imageSize();
    const base = `Photo, ${width} × ${height} pixels`;
    if (!state.painting) return `${base}.`;
    const photoShare = Math.round(state.split * 100);
    return `${base}, compared with its painting: photo on the left ${photoShare} %, painting on the right.`;
  }

  function draw() {
    frame = 0;
    const { dpr, size, view, photo, painting } = state;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    canvas.dataset.photo = photo ? 'loaded' : 'none';
    canvas.dataset.painting = painting ? 'loaded' : 'none';
    canvas.setAttribute('aria-label', describe());
    if (!photo) return;

    const { width, height } = imageSize();
    const toImage = () => ctx.setTransform(
      dpr * view.scale, 0, 0, dpr * view.scale, dpr * view.offsetX, dpr * view.offsetY);
    const toScreen = () => ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    // Enlarged far enough to see single pixels, show them sharp rather than blurred.
    ctx.imageSmoothingEnabled = view.scale < 2;
    ctx.imageSmoothingQuality = 'high';

    toImage();
    ctx.save();
    ctx.shadowColor = 'rgba(0, 0, 0, 0.45)';
    ctx.shadowBlur = 18 * dpr;
    ctx.fillStyle = '#000';
    ctx.fillRect(0, 0, width, height);
    ctx.restore();

    const splitX = painting ? state.split * size.width : size.width;
    ctx.save();
    toScreen();
    ctx.beginPath();
    ctx.rect(0, 0, splitX, size.height);
    ctx.clip();
    toImage();
    ctx.drawImage(photo, 0, 0, width, height);
    ctx.restore();

    if (!painting) return;
    ctx.save();
    toScreen();
    ctx.beginPath();
    ctx.rect(splitX, 0, size.width - splitX, size.height);
    ctx.clip();
    toImage();
    ctx.drawImage(painting, 0, 0, width, height);
    if (state.blend > 0) {
      ctx.globalAlpha = state.blend;
      ctx.drawImage(photo, 0, 0, width, height);
      ctx.globalAlpha = 1;
    }
    ctx.restore();

    toScreen();
    ctx.save();
    ctx.strokeStyle = 'rgba(0, 0, 0, 0.35)';
    ctx.lineWidth = 4;
    ctx.beginPath();
    ctx.moveTo(splitX, 0);
    ctx.lineTo(splitX, size.height);
    ctx.stroke();
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = 2;
    ctx.stroke();
    ctx.restore();
  }

  function resize(width, height) {
    const dpr = window.devicePixelRatio || 1;
    const old = state.size;
    state.size = { width: Math.max(1, width), height: Math.max(1, height) };
    state.dpr = dpr;
    canvas.width = Math.round(state.size.width * dpr);
    canvas.height = Math.round(state.size.height * dpr);
    if (state.photo) {
      if (state.fitted) fit();
      else setView(panBy(state.view, (state.size.width - old.width) / 2, (state.size.height - old.height) / 2));
    }
    schedule();
  }

  const observer = new ResizeObserver((entries) => {
    const box = entries[entries.length - 1].contentRect;
    resize(box.width, box.height);
  });
  observer.observe(canvas);

  const removeListeners = combine([
    listen(canvas, 'wheel', (event) => {
      if (!state.photo) return;
      event.preventDefault();
      const delta = Math.max(-200, Math.min(200, wheelDelta(event, state.size.height)));
      zoom(Math.exp(-delta * WHEEL_SENSITIVITY), eventPoint(canvas, event));
    }, { passive: false }),

    listen(canvas, 'pointerdown', (event) => {
      if (!state.photo || event.button !== 0) return;
      canvas.setPointerCapture(event.pointerId);
      drag = { id: event.pointerId, last: eventPoint(canvas, event) };
      canvas.classList.add('is-dragging');
    }),
    listen(canvas, 'pointermove', (event) => {
      if (!drag || event.pointerId !== drag.id) return;
      const point = eventPoint(canvas, event);
      setView(panBy(state.view, point.x - drag.last.x, point.y - drag.last.y));
      drag.last = point;
    }),
    ...['pointerup', 'pointercancel', 'lostpointercapture'].map((type) => listen(canvas, type, (event) => {
      if (!drag || event.pointerId !== drag.id) return;
      drag = null;
      canvas.classList.remove('is-dragging');
    })),
    listen(canvas, 'dblclick', (event) => {
      if (state.photo) zoom(2, eventPoint(canvas, event));
    }),

    listen(canvas, 'keydown', (event) => {
      if (!state.photo || event.altKey || event.ctrlKey || event.metaKey) return;
      const step = event.shiftKey ? PAN_STEP * 4 : PAN_STEP;
      const moves = {
        ArrowLeft: [step, 0], ArrowRight: [-step, 0], ArrowUp: [0, step], ArrowDown: [0, -step],
      };
      if (moves[event.key]) {
        setView(panBy(state.view, ...moves[event.key]));
      } else if (event.key === '+' || event.key === '=') {
        zoom(ZOOM_STEP);
      } else if (event.key === '-' || event.key === '_') {
        zoom(1 / ZOOM_STEP);
      } else if (event.key === '0') {
        fit();
      } else {
        return;
      }
      event.preventDefault();
    }),
  ]);

  schedule();

  return {
    /** Show a new photo (fitted to the view); any painting shown before is dropped. */
    setPhoto(img) {
      state.photo = img;
      state.painting = null;
      fit();
      schedule();
    },

    /** Show a painting of the current photo right of the split, or none. */
    setPainting(img) {
      state.painting = img;
      schedule();
    },

    /** @param {number} fraction 0 shows only the painting, 1 only the photo */
    setSplit(fraction) {
      state.split = Math.min(1, Math.max(0, fraction));
      schedule();
    },

    /** @param {number} fraction 0 shows the painting as it is, 1 the photo in its place */
    setBlend(fraction) {
      state.blend = Math.min(1, Math.max(0, Number(fraction) || 0));
      schedule();
    },

    zoomIn: () => zoom(ZOOM_STEP),
    zoomOut: () => zoom(1 / ZOOM_STEP),
    fit,

    /**
     * The image pixel under a canvas point, or null outside the photo.
     *
     * @param {{x: number, y: number}} point canvas CSS pixels
     */
    pixelAt(point) {
      if (!state.photo) return null;
      const p = screenToImage(state.view, point);
      const { width, height } = imageSize();
      if (p.x < 0 || p.y < 0 || p.x >= width || p.y >= height) return null;
      return { x: Math.floor(p.x), y: Math.floor(p.y) };
    },

    /** A plain copy of what is shown, for tests and for saving. */
    toData() {
      return {
        photo: state.photo ? imageSize() : null,
        painting: state.painting
          ? { width: state.painting.naturalWidth, height: state.painting.naturalHeight } : null,
        split: state.split,
        blend: state.blend,
        view: { ...state.view },
        fitted: state.fitted,
      };
    },

    destroy() {
      removeListeners();
      observer.disconnect();
      if (frame) window.cancelAnimationFrame(frame);
    },
  };
}
