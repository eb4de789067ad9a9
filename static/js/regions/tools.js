/**
 * The Regions panel's tools: select, polygon, lasso, brush and eraser. They turn pointer gestures on the
 * stage (through overlay.js) and keys into a selection or a new shape: `state.draft` while it is drawn,
 * handed to `addShape` when it is finished.
 */

import { newName, regionAt, replayId } from './state.js';

export const TOOLS = [
  { name: 'select', label: 'Select', help: 'Click a region to select it; Shift-click adds to the selection.' },
  { name: 'polygon', label: 'Polygon', help: 'Click the corners; click the first point again, double-click or press Enter to close. Esc cancels, Backspace removes the last point.' },
  { name: 'lasso', label: 'Lasso', help: 'Drag around an area.' },
  { name: 'brush', label: 'Brush', help: 'Paint onto the selected region, or a new one when none is selected.' },
  { name: 'eraser', label: 'Eraser', help: 'Paint pixels back into the background.' },
];
const CLOSE_DISTANCE = 8; // CSS pixels from the first polygon point that close it
const MIN_STEP = 2; // CSS pixels between recorded freehand points

/**
 * @param {object} state the panel's state (state.js)
 * @param {{overlay: ReturnType<import('../overlay.js').createOverlay>, stage: HTMLCanvasElement,
 *          notice: ReturnType<import('../notice.js').createNotice>,
 *          ui: ReturnType<import('./panel.js').buildPanel>, addShape: (shape: object) => void,
 *          select: (name: string|null, options?: {add?: boolean}) => void,
 *          onToolChange: (tool: string) => void}} parts
 * @returns the pointer and tap handlers for the overlay, the stage's key handler, and `setTool`
 */
export function createTools(state, { overlay, stage, notice, ui, addShape, select, onToolChange }) {
  function setTool(name) {
    state.tool = name;
    state.draft = null;
    for (const [tool, button] of ui.toolButtons) button.setAttribute('aria-pressed', tool === name ? 'true' : 'false');
    ui.toolHelp.textContent = TOOLS.find((t) => t.name === name).help;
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
      addShape({ type: draft.type, points: draft.points, name: newName(state) });
    } else {
      overlay.redraw();
    }
  }

  function freehandShape(draft) {
    if (draft.type === 'lasso') {
      return draft.points.length >= 3 ? { type: 'lasso', points: draft.points, name: newName(state) } : null;
    }
    if (draft.type === 'eraser') return { type: 'eraser', points: draft.points, radius: draft.radius };
    const target = state.selected.length === 1 && state.mode === 'shapes' ? replayId(state, state.selected[0]) : null;
    return target === null
      ? { type: 'brush', points: draft.points, radius: draft.radius, name: newName(state) }
      : { type: 'brush', points: draft.points, radius: draft.radius, region: target };
  }

  const drawing = () => state.used && state.tool !== 'select' && Boolean(state.image);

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
        // Drawn shapes edit the automatic segmentation: they are replayed over it, which stays as it was.
        notice.info('Drawing over the automatic segmentation: the shape becomes a region of its own cut out '
          + 'of the segments (the brush adds to the selected segment). “Undo shape” takes it back.');
        state.base = state.segmentation;
        state.mode = 'shapes';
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
      state.draft = { type: state.tool, points: [at], radius: Number(ui.brushSize.value) };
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

  /** A click with the select tool selects the region under it (Shift, Ctrl or Cmd: adds it). */
  function tap(point, event) {
    if (!state.used || state.tool !== 'select' || !state.labels) return false;
    const region = regionAt(state, point);
    select(region ? region.name : null, { add: Boolean(region) && (event.shiftKey || event.ctrlKey || event.metaKey) });
    return true;
  }

  /** Enter closes the polygon being drawn, Escape drops it (or else the selection), Backspace its last point. */
  function keydown(event) {
    if (!state.used) return;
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
  }

  return { setTool, pointerHandler, tap, keydown };
}
