/**
 * The Regions layer of the drawing overlay (overlay.js), in image pixel coordinates: the region picture or
 * the propagated map, the dimming mask of the selection, the shapes sent and not answered yet, the shape
 * being drawn and the brush outline. Everything is drawn from the panel's state and its `pictures`.
 */

/** The decoded pictures the layer shows; filled from the server's images, null until then. */
export function createPictures() {
  return {
    overlay: null, // the segmentation's region colours
    mask: null, // dims everything outside the selection (labels-worker.js)
    map: null, // the propagated map of one style parameter
  };
}

function tracePath(ctx, points, closed) {
  ctx.beginPath();
  points.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  if (closed) ctx.closePath();
}

/**
 * One shape; `px` is one screen pixel in image pixels. A draft polygon is open, follows the pointer to
 * `hover` and shows its corners.
 */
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

/**
 * The overlay layer function of the Regions panel.
 *
 * @param {object} state the panel's state (state.js)
 * @param {ReturnType<typeof createPictures>} pictures
 * @param {() => number} brushRadius the brush size chosen, in image pixels
 * @returns {(ctx: CanvasRenderingContext2D, view: {scale: number, image: {width: number, height: number}}) => void}
 */
export function regionsLayer(state, pictures, brushRadius) {
  return (ctx, { scale, image }) => {
    if (!state.used) return;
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
      ctx.arc(state.hover.x, state.hover.y, brushRadius(), 0, Math.PI * 2);
      ctx.lineWidth = 1.5 * px;
      ctx.strokeStyle = '#fff';
      ctx.stroke();
    }
  };
}
