/**
 * Web worker for the pixel work of the Regions panel (STYLE: heavy pixel work off the main thread).
 *
 * The server sends a segmentation as a 16-bit grayscale label PNG (pixel value = region id). A canvas would
 * decode it to 8 bits and lose the ids, so it is decoded here: chunks parsed, IDAT inflated with the
 * browser's DecompressionStream, scanline filters undone.
 *
 * Messages in:  {type: 'load', ticket, buffer}             -> {type: 'loaded', ticket, width, height, labels}
 *               {type: 'mask', ticket, selected: [ids]}     -> {type: 'mask', ticket, width, height, pixels}
 * Errors:       {type: 'error', ticket, message}
 * `buffer` is the label PNG's bytes (fetched by the page through api.js). Buffers are transferred, never
 * copied twice.
 */

let current = null; // {width, height, labels: Uint16Array}

const PNG_SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];
const CHANNELS = { 0: 1, 2: 3, 4: 2, 6: 4 };

async function inflate(parts) {
  const stream = new Blob(parts).stream().pipeThrough(new DecompressionStream('deflate'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

function paeth(a, b, c) {
  const p = a + b - c;
  const pa = Math.abs(p - a);
  const pb = Math.abs(p - b);
  const pc = Math.abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

/** Undo the per-scanline filters in place; returns the raw rows without their filter bytes. */
function unfilter(data, height, stride, bpp) {
  const out = new Uint8Array(height * stride);
  for (let y = 0; y < height; y += 1) {
    const filter = data[y * (stride + 1)];
    const src = y * (stride + 1) + 1;
    const row = y * stride;
    const prev = row - stride;
    for (let i = 0; i < stride; i += 1) {
      const raw = data[src + i];
      const a = i >= bpp ? out[row + i - bpp] : 0;
      const b = y > 0 ? out[prev + i] : 0;
      const c = y > 0 && i >= bpp ? out[prev + i - bpp] : 0;
      let value;
      switch (filter) {
        case 0: value = raw; break;
        case 1: value = raw + a; break;
        case 2: value = raw + b; break;
        case 3: value = raw + ((a + b) >> 1); break;
        case 4: value = raw + paeth(a, b, c); break;
        default: throw new Error(`the label image has an unknown PNG filter ${filter} on row ${y}`);
      }
      out[row + i] = value & 255;
    }
  }
  return out;
}

async function decodeLabels(buffer) {
  const bytes = new Uint8Array(buffer);
  const view = new DataView(buffer);
  if (!PNG_SIGNATURE.every((value, i) => bytes[i] === value)) throw new Error('the label image is not a PNG');
  let offset = 8;
  let header = null;
  const idat = [];
  while (offset + 8 <= bytes.length) {
    const length = view.getUint32(offset);
    const type = String.fromCharCode(...bytes.subarray(offset + 4, offset + 8));
    const body = bytes.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      header = {
        width: view.getUint32(offset + 8), height: view.getUint32(offset + 12),
        depth: body[8], color: body[9], interlace: body[12],
      };
    } else if (type === 'IDAT') {
      idat.push(body);
    } else if (type === 'IEND') {
      break;
    }
    offset += 12 + length;
  }
  if (!header) throw new Error('the label image has no IHDR chunk');
  const { width, height, depth, color, interlace } = header;
  const channels = CHANNELS[color];
  if (!channels || (depth !== 8 && depth !== 16) || interlace !== 0) {
    throw new Error(`the label image is an unsupported PNG (colour type ${color}, ${depth} bits, interlace ${interlace})`);
  }
  const bytesPerSample = depth / 8;
  const bpp = channels * bytesPerSample;
  const rows = unfilter(await inflate(idat), height, width * bpp, bpp);
  const labels = new Uint16Array(width * height);
  for (let i = 0; i < labels.length; i += 1) {
    const at = i * bpp; // the first channel holds the id
    labels[i] = depth === 16 ? (rows[at] << 8) | rows[at + 1] : rows[at];
  }
  return { width, height, labels };
}

/** RGBA pixels darkening everything outside the selected regions. */
function dimMask(selected) {
  const { width, height, labels } = current;
  const keep = new Set(selected);
  const pixels = new Uint8ClampedArray(width * height * 4);
  for (let i = 0; i < labels.length; i += 1) {
    if (keep.has(labels[i])) continue;
    pixels[i * 4] = 10;
    pixels[i * 4 + 1] = 12;
    pixels[i * 4 + 2] = 18;
    pixels[i * 4 + 3] = 160;
  }
  return pixels;
}

self.addEventListener('message', async (event) => {
  const { type, ticket } = event.data;
  try {
    if (type === 'load') {
      current = await decodeLabels(event.data.buffer);
      const copy = current.labels.slice();
      self.postMessage({ type: 'loaded', ticket, width: current.width, height: current.height, labels: copy },
        [copy.buffer]);
    } else if (type === 'mask') {
      if (!current) throw new Error('no label image is loaded');
      const pixels = dimMask(event.data.selected);
      self.postMessage({ type: 'mask', ticket, width: current.width, height: current.height, pixels },
        [pixels.buffer]);
    }
  } catch (err) {
    self.postMessage({ type: 'error', ticket, message: err.message || String(err) });
  }
});
