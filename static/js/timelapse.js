/**
 * The time-lapse of the shown painting: its strokes replayed in their drawing order on the stage canvas, with
 * play / pause, a scrubber and a speed control, and its downloads (animated WebP, MP4).
 *
 * The server renders the frames with the real renderer (`GET links.timelapse_webp`, built by a worker: 202 +
 * Retry-After until it exists) as one animated WebP; the player decodes its frames with WebCodecs'
 * `ImageDecoder` (one at a time, when shown) and hands each to `showFrame`, which puts it where the painting is.
 * A browser without `ImageDecoder` shows the animated WebP as an image instead (it plays, without scrubbing).
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';
import { saveBlob } from './export.js';

const SPEEDS = [[0.5, '½×'], [1, '1×'], [2, '2×'], [4, '4×']];

/** Stroke count shown after frame `index` of `frames`: the server's checkpoints (renders.py, replay.py). */
export function strokesAtFrame(index, frames, strokes) {
  if (!strokes || frames <= 0) return 0;
  const n = Math.min(frames, strokes);
  return Math.min(strokes, Math.max(1, Math.ceil(((index + 1) * strokes) / n)));
}

/**
 * @param {HTMLElement} root an empty container in the result card
 * @param {object} api the client of api.js
 * @param {{notice: object, showFrame: (image: CanvasImageSource) => void, restore: () => void}} hooks
 *   `showFrame` draws a frame where the painting is shown; `restore` puts the finished painting back
 * @returns {{show(painting: object|null): void, destroy(): void, readonly playing: boolean}}
 */
export function createTimelapse(root, api, { notice, showFrame, restore }) {
  const open = el('button', { type: 'button', className: 'button button-secondary', id: 'timelapse-open',
    textContent: 'Time-lapse' });
  const play = el('button', { type: 'button', className: 'button button-secondary', id: 'timelapse-play',
    textContent: 'Play', 'aria-pressed': 'false' });
  const scrub = el('input', { type: 'range', id: 'timelapse-scrub', min: '0', max: '0', value: '0', step: '1',
    'aria-label': 'Time-lapse position' });
  const speed = el('select', { id: 'timelapse-speed', 'aria-label': 'Time-lapse speed' },
    SPEEDS.map(([value, label]) => el('option', { value: String(value), textContent: label, selected: value === 1 })));
  const close = el('button', { type: 'button', className: 'button button-ghost', id: 'timelapse-close',
    textContent: 'Show the painting' });
  const webp = el('button', { type: 'button', className: 'button button-ghost', id: 'timelapse-webp',
    textContent: 'Download WebP' });
  const mp4 = el('button', { type: 'button', className: 'button button-ghost', id: 'timelapse-mp4',
    textContent: 'Download MP4' });
  const status = el('p', { className: 'hint', id: 'timelapse-status', role: 'status' });
  const fallback = el('img', { id: 'timelapse-image', alt: 'Time-lapse of the painting', hidden: true });
  const player = el('div', { className: 'timelapse-player', id: 'timelapse-player', hidden: true },
    [el('div', { className: 'timelapse-row' }, [play, speed, close]), scrub, el('div', { className: 'timelapse-row' },
      [webp, mp4]), fallback]);
  root.replaceChildren(open, player, status);
  root.hidden = true;

  const frameCanvas = document.createElement('canvas');
  frameCanvas.id = 'timelapse-frame';
  let painting = null;
  let controller = null;
  let source = null; // {blob, filename, decoder, count, durations}
  let index = 0;
  let timer = null;
  let drawing = Promise.resolve();

  function label() {
    if (!source || !painting) return;
    const strokes = strokesAtFrame(index, source.count, painting.stroke_count);
    status.textContent = `Frame ${index + 1} of ${source.count} · about ${strokes.toLocaleString()} of `
      + `${(painting.stroke_count ?? 0).toLocaleString()} strokes`;
  }

  async function drawFrame(k) {
    const current = source;
    if (!current?.decoder) return;
    const { image } = await current.decoder.decode({ frameIndex: k });
    if (current !== source) { // closed or replaced meanwhile: the painting is back
      image.close();
      return;
    }
    try {
      if (frameCanvas.width !== image.displayWidth || frameCanvas.height !== image.displayHeight) {
        frameCanvas.width = image.displayWidth;
        frameCanvas.height = image.displayHeight;
      }
      frameCanvas.getContext('2d').drawImage(image, 0, 0);
      current.durations[k] = (image.duration ?? 0) / 1000 || current.durations[k];
    } finally {
      image.close();
    }
    showFrame(frameCanvas);
  }

  function seek(k) {
    if (!source) return;
    index = Math.max(0, Math.min(source.count - 1, k));
    scrub.value = String(index);
    label();
    const target = index;
    drawing = drawing.then(() => (target === index ? drawFrame(target) : null)).catch((err) => {
      notice.error(`The time-lapse frame could not be shown: ${err.message}`);
    });
    return drawing;
  }

  function stop() {
    clearTimeout(timer);
    timer = null;
    play.textContent = 'Play';
    play.setAttribute('aria-pressed', 'false');
  }

  function tick() {
    const wait = (source.durations[index] || 83) / Number(speed.value);
    timer = setTimeout(async () => {
      if (!source || timer === null) return;
      if (index >= source.count - 1) {
        stop();
        return;
      }
      await seek(index + 1);
      if (timer !== null) tick();
    }, wait);
  }

  function start() {
    if (!source?.decoder) return;
    if (index >= source.count - 1) seek(0);
    play.textContent = 'Pause';
    play.setAttribute('aria-pressed', 'true');
    clearTimeout(timer);
    timer = 0;
    tick();
  }

  async function load() {
    controller?.abort();
    controller = new AbortController();
    const shown = painting;
    open.disabled = true;
    status.textContent = 'Preparing the time-lapse…';
    try {
      const { blob, filename } = await api.fetchExport(shown.links.timelapse_webp, {
        signal: controller.signal,
        onBuilding: () => { status.textContent = 'Rendering the time-lapse stroke by stroke on the server…'; },
      });
      if (painting !== shown) return;
      source = { blob, filename, decoder: null, count: 1, durations: [] };
      if (typeof ImageDecoder === 'function') {
        const decoder = new ImageDecoder({ data: await blob.arrayBuffer(), type: 'image/webp' });
        await decoder.tracks.ready;
        source.decoder = decoder;
        source.count = decoder.tracks.selectedTrack.frameCount;
        source.durations = new Array(source.count).fill(0);
        scrub.max = String(source.count - 1);
        scrub.disabled = play.disabled = false;
        fallback.hidden = true;
      } else {
        fallback.src = URL.createObjectURL(blob);
        fallback.hidden = false;
        scrub.disabled = play.disabled = true;
      }
      player.hidden = false;
      open.hidden = true;
      await seek(0);
      start();
    } catch (err) {
      if (err.name === 'AbortError') return;
      status.textContent = '';
      notice.error(`The time-lapse is not available: ${err.message}`);
    } finally {
      open.disabled = false;
    }
  }

  function reset() {
    stop();
    controller?.abort();
    source?.decoder?.close();
    if (fallback.src) URL.revokeObjectURL(fallback.src);
    fallback.removeAttribute('src');
    source = null;
    index = 0;
    player.hidden = true;
    open.hidden = false;
    status.textContent = '';
  }

  async function downloadMp4() {
    mp4.disabled = true;
    const shown = painting;
    try {
      const { blob, filename } = await api.fetchExport(shown.links.timelapse_mp4, {
        onBuilding: () => { status.textContent = 'Encoding the MP4 on the server…'; },
      });
      saveBlob(blob, filename ?? 'timelapse.mp4');
      label();
    } catch (err) {
      notice.error(`The MP4 is not available: ${err.message}`);
    } finally {
      mp4.disabled = false;
    }
  }

  const remove = combine([
    listen(open, 'click', load),
    listen(play, 'click', () => (timer === null ? start() : stop())),
    listen(scrub, 'input', () => { stop(); seek(Number(scrub.value)); }),
    listen(close, 'click', () => { reset(); restore(); }),
    listen(webp, 'click', () => { if (source) saveBlob(source.blob, source.filename ?? 'timelapse.webp'); }),
    listen(mp4, 'click', downloadMp4),
  ]);

  return {
    show(next) {
      const replaying = source !== null;
      reset();
      if (replaying) restore();
      // A painter whose strokes do not re-render (oil stamps, dots, tiles) has no time-lapse.
      painting = next && next.links?.timelapse_webp && next.replayable !== false ? next : null;
      root.hidden = !painting;
    },
    get playing() {
      return timer !== null;
    },
    destroy() {
      reset();
      remove();
    },
  };
}
