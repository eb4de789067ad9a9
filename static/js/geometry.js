/**
 * View geometry of the canvas: pure functions over a view `{scale, offsetX, offsetY}`.
 *
 * A point of the image (in image pixels) appears on screen at `image * scale + offset`, in CSS pixels
 * relative to the canvas's top-left corner. `screenToImage` is the one place that goes the other way.
 */

/** Smallest and largest zoom relative to the image's own pixels. */
export const MAX_SCALE = 32;
const MIN_SCALE_OF_FIT = 0.25;

/**
 * Convert a point on the canvas (CSS pixels from its top-left corner) to image pixel coordinates.
 *
 * @param {{scale: number, offsetX: number, offsetY: number}} view
 * @param {{x: number, y: number}} point
 * @returns {{x: number, y: number}}
 */
export function screenToImage(view, point) {
  return {
    x: (point.x - view.offsetX) / view.scale,
    y: (point.y - view.offsetY) / view.scale,
  };
}

/**
 * The position of a pointer or mouse event on the canvas, in CSS pixels from its top-left corner.
 *
 * @param {HTMLElement} canvas
 * @param {{clientX: number, clientY: number}} event
 * @returns {{x: number, y: number}}
 */
export function eventPoint(canvas, event) {
  const rect = canvas.getBoundingClientRect();
  return { x: event.clientX - rect.left, y: event.clientY - rect.top };
}

/**
 * The view that shows the whole image centred in the viewport, never enlarged beyond its own pixels.
 *
 * @param {{width: number, height: number}} image
 * @param {{width: number, height: number}} viewport
 * @param {number} [margin] free CSS pixels kept on every side
 */
export function fitView(image, viewport, margin = 16) {
  const availW = Math.max(1, viewport.width - 2 * margin);
  const availH = Math.max(1, viewport.height - 2 * margin);
  const scale = Math.min(1, availW / image.width, availH / image.height);
  return {
    scale,
    offsetX: (viewport.width - image.width * scale) / 2,
    offsetY: (viewport.height - image.height * scale) / 2,
  };
}

/**
 * The zoom limits for an image in a viewport: from a quarter of the fitted size to MAX_SCALE.
 */
export function scaleLimits(image, viewport) {
  const fit = fitView(image, viewport).scale;
  return { min: Math.min(fit, 1) * MIN_SCALE_OF_FIT, max: MAX_SCALE };
}

/**
 * Zoom by `factor` keeping the image point under `anchor` (canvas CSS pixels) where it is.
 *
 * @param {{scale: number, offsetX: number, offsetY: number}} view
 * @param {number} factor > 1 zooms in
 * @param {{x: number, y: number}} anchor
 * @param {{min: number, max: number}} limits
 */
export function zoomAt(view, factor, anchor, limits) {
  const scale = Math.min(limits.max, Math.max(limits.min, view.scale * factor));
  const fixed = screenToImage(view, anchor);
  return {
    scale,
    offsetX: anchor.x - fixed.x * scale,
    offsetY: anchor.y - fixed.y * scale,
  };
}

/**
 * Move the view by a screen distance.
 */
export function panBy(view, dx, dy) {
  return { ...view, offsetX: view.offsetX + dx, offsetY: view.offsetY + dy };
}

/**
 * Keep at least `keep` CSS pixels of the image inside the viewport so it cannot be lost off-screen.
 */
export function clampView(view, image, viewport, keep = 48) {
  const w = image.width * view.scale;
  const h = image.height * view.scale;
  const minX = Math.min(keep, w) - w;
  const minY = Math.min(keep, h) - h;
  const maxX = viewport.width - Math.min(keep, w);
  const maxY = viewport.height - Math.min(keep, h);
  return {
    ...view,
    offsetX: Math.min(maxX, Math.max(minX, view.offsetX)),
    offsetY: Math.min(maxY, Math.max(minY, view.offsetY)),
  };
}
