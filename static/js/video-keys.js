/**
 * The video page's keyframes and the keyframes JSON they become (README, "Keyframes").
 *
 * A keyframe is `{frame, preset, label, shapes, styles, elements}`: the style of the whole frame (region 0),
 * the regions drawn on that frame (the Regions tools' shapes, in source-frame pixels, each a new region in
 * drawing order), a preset per region name, and design elements `{kind, x, y, rotation, radius}` in
 * source-frame pixels. The request sent to the server is built here at the size the server works at
 * (`workingShape`, as `painter.imageio.resized_shape`): region maps become inline label lists of exactly
 * that shape, element positions and radii are scaled to it.
 */

/** Python's round(): halves to even, so the working size matches the server's to the pixel. */
export function roundHalfEven(x) {
  const r = Math.round(x);
  return Math.abs(x - Math.trunc(x)) === 0.5 && r % 2 !== 0 ? r - 1 : r;
}

/** The (height, width) the server shrinks a `width` × `height` clip to for `maxSize`. */
export function workingShape(width, height, maxSize) {
  const longest = Math.max(width, height);
  if (!maxSize || longest <= maxSize) return [height, width];
  const scale = maxSize / longest;
  const fit = (v) => Math.max(1, Math.min(maxSize, roundHalfEven(v * scale)));
  return [fit(height), fit(width)];
}

/** The region shapes of a keyframe that make a region (every shape but erasers), in id order from 1. */
export const regionShapes = (key) => key.shapes.filter((s) => s.type !== 'eraser');

/**
 * The label map of a keyframe's shapes at `[height, width]`, as a list of rows (0 background, shape i → i+1).
 * Later shapes paint over earlier ones, erasers paint back to 0; a pixel belongs to a shape where at least
 * half of it is covered.
 */
export function labelRows(key, source, [height, width]) {
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  const ctx = canvas.getContext('2d', { willReadFrequently: true });
  const labels = new Uint16Array(width * height);
  const sx = width / source.width;
  const sy = height / source.height;
  let id = 0;
  for (const shape of key.shapes) {
    const value = shape.type === 'eraser' ? 0 : (id += 1);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, width, height);
    // pixel centres at integers (the engine's convention): canvas pixel c covers [c - 0.5, c + 0.5)
    ctx.setTransform(sx, 0, 0, sy, 0.5, 0.5);
    ctx.beginPath();
    shape.points.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    if (shape.type === 'brush' || shape.type === 'eraser') {
      if (shape.points.length === 1) ctx.lineTo(shape.points[0][0] + 0.01, shape.points[0][1]);
      ctx.lineCap = 'round';
      ctx.lineJoin = 'round';
      ctx.lineWidth = 2 * shape.radius;
      ctx.strokeStyle = '#fff';
      ctx.stroke();
    } else {
      ctx.closePath();
      ctx.fillStyle = '#fff';
      ctx.fill();
    }
    const alpha = ctx.getImageData(0, 0, width, height).data;
    for (let i = 0; i < labels.length; i += 1) if (alpha[4 * i + 3] >= 128) labels[i] = value;
  }
  const rows = [];
  for (let r = 0; r < height; r += 1) rows.push(Array.from(labels.subarray(r * width, (r + 1) * width)));
  return rows;
}

/** What a keyframe sets, in a few words ("Pointillist · 1 region · 1 element"). */
export function describeKey(key) {
  const n = regionShapes(key).length;
  const m = key.elements.length;
  const parts = [key.label];
  if (n) parts.push(`${n} region${n === 1 ? '' : 's'}`);
  if (m) parts.push(`${m} element${m === 1 ? '' : 's'}`);
  return parts.join(' · ');
}

/**
 * The keyframes JSON of `keys` for a request at `maxSize` on the longest side, or null without keys.
 *
 * @param {object[]} keys sorted by frame
 * @param {{width: number, height: number}} source the clip's size
 * @param {number} maxSize
 */
export function keyframesDocument(keys, source, maxSize) {
  if (!keys.length) return null;
  const shape = workingShape(source.width, source.height, maxSize);
  const scale = shape[1] / source.width;
  const doc = { format: 'painterly.keyframes', version: 1, preset: keys[0].preset, styles: [] };
  const regions = {};
  const elements = [];
  for (const key of keys) {
    doc.styles.push({ frame: key.frame, region: 0, preset: key.preset });
    const shapes = regionShapes(key);
    if (shapes.length) {
      regions[String(key.frame)] = labelRows(key, source, shape);
      shapes.forEach((s, i) => {
        doc.styles.push({ frame: key.frame, region: i + 1, preset: key.styles[s.name] ?? key.preset });
      });
    }
    for (const e of key.elements) {
      elements.push({
        frame: key.frame, kind: e.kind, x: e.x * scale, y: e.y * scale, rotation: e.rotation,
        radius: Math.max(1, e.radius * scale),
      });
    }
  }
  if (Object.keys(regions).length) doc.regions = regions;
  if (elements.length) doc.elements = elements;
  return doc;
}
