/**
 * The drawing overlay: a second canvas over the viewer's, for regions, shapes being drawn and field glyphs,
 * and the pointer router that lets the Regions and Field panels take a gesture before the viewer pans.
 *
 * The overlay canvas never receives events itself (pointer-events: none), so wheel zoom and keyboard keep
 * going to the viewer. Pointer handlers are asked on pointerdown, in the capture phase on the stage's
 * wrapper, before the viewer sees the event: the first whose `down` returns true owns the gesture (the
 * viewer does not pan) and gets its `move` and `up`. A press that nobody claims and that does not move is
 * a tap, handed to the tap handlers (region selection).
 *
 * Layers draw in image pixel coordinates; `draw(ctx, {scale})` replays them from their own data, and
 * `scale` lets them keep line widths and handles a constant size on screen.
 */

import { listen, combine } from './events.js';
import { eventPoint, screenToImage } from './geometry.js';

const TAP_SLOP = 4; // CSS pixels a press may move and still count as a tap

/**
 * @param {{canvas: HTMLCanvasElement, stage: HTMLCanvasElement, wrap: HTMLElement,
 *          viewer: ReturnType<import('./viewer.js').createViewer>}} parts
 */
export function createOverlay({ canvas, stage, wrap, viewer }) {
  const ctx = canvas.getContext('2d');
  const layers = [];
  const handlers = [];
  const taps = [];
  let frame = 0;
  let gesture = null; // {handler, id} while a handler owns the pointer
  let press = null; // {id, x, y, moved} for an unclaimed press that may become a tap

  const view = () => viewer.toData().view;
  const photo = () => viewer.toData().photo;

  /** The image point under a pointer event (not rounded, may lie outside the image). */
  function toImage(event) {
    return screenToImage(view(), eventPoint(stage, event));
  }

  function draw() {
    frame = 0;
    const dpr = window.devicePixelRatio || 1;
    const width = Math.round(stage.clientWidth * dpr);
    const height = Math.round(stage.clientHeight * dpr);
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!photo()) return;
    const { scale, offsetX, offsetY } = view();
    for (const layer of layers) {
      ctx.save();
      ctx.setTransform(dpr * scale, 0, 0, dpr * scale, dpr * offsetX, dpr * offsetY);
      layer(ctx, { scale, image: photo() });
      ctx.restore();
    }
  }

  function redraw() {
    if (!frame) frame = window.requestAnimationFrame(draw);
  }

  function owner(event) {
    return gesture && gesture.id === event.pointerId ? gesture.handler : null;
  }

  const observer = new ResizeObserver(redraw);
  observer.observe(stage);

  const remove = combine([
    listen(wrap, 'pointerdown', (event) => {
      if (event.target !== stage || event.button !== 0 || !photo()) return;
      const point = toImage(event);
      const handler = handlers.find((h) => h.down(point, event));
      if (handler) {
        event.stopPropagation(); // the viewer does not pan
        event.preventDefault();
        stage.focus({ preventScroll: true });
        stage.setPointerCapture(event.pointerId);
        gesture = { handler, id: event.pointerId };
        redraw();
        return;
      }
      const at = eventPoint(stage, event);
      press = { id: event.pointerId, x: at.x, y: at.y, moved: false };
    }, { capture: true }),

    listen(stage, 'pointermove', (event) => {
      const handler = owner(event);
      const point = toImage(event);
      if (handler) {
        handler.move?.(point, event);
        redraw();
        return;
      }
      if (press && press.id === event.pointerId) {
        const at = eventPoint(stage, event);
        if (Math.hypot(at.x - press.x, at.y - press.y) > TAP_SLOP) press.moved = true;
      }
      if (!event.buttons) {
        const cursor = handlers.map((h) => h.cursor?.(point)).find(Boolean);
        stage.style.cursor = cursor || '';
      }
    }),

    ...['pointerup', 'pointercancel'].map((type) => listen(stage, type, (event) => {
      const handler = owner(event);
      if (handler) {
        gesture = null;
        handler.up?.(toImage(event), event, { cancelled: type === 'pointercancel' });
        redraw();
        return;
      }
      if (press && press.id === event.pointerId) {
        const tap = type === 'pointerup' && !press.moved;
        press = null;
        if (tap) {
          const point = toImage(event);
          taps.some((fn) => fn(point, event));
        }
      }
    })),

    // A double click finishing a polygon must not also zoom.
    listen(wrap, 'dblclick', (event) => {
      if (event.target === stage && handlers.some((h) => h.active?.())) event.stopPropagation();
    }, { capture: true }),
  ]);

  return {
    /** Add a drawing layer `(ctx, {scale, image}) => void`, drawn in image pixels; returns its remover. */
    addLayer(layer) {
      layers.push(layer);
      redraw();
      return () => {
        layers.splice(layers.indexOf(layer), 1);
        redraw();
      };
    },

    /**
     * Add a pointer handler `{down(point, event) -> bool, move?, up?, cursor?(point) -> string, active?()}`;
     * handlers added first are asked first. Returns its remover.
     */
    addPointerHandler(handler) {
      handlers.push(handler);
      return () => handlers.splice(handlers.indexOf(handler), 1);
    },

    /** Add a tap handler `(point, event) -> bool` (true: handled, later ones are not asked). */
    addTapHandler(fn) {
      taps.push(fn);
      return () => taps.splice(taps.indexOf(fn), 1);
    },

    redraw,
    toImage,
    /** The current photo's size, or null. */
    imageSize: photo,
    /** Image pixels per CSS pixel at the current zoom. */
    pixelSize: () => 1 / view().scale,

    destroy() {
      remove();
      observer.disconnect();
      if (frame) window.cancelAnimationFrame(frame);
    },
  };
}
