/**
 * Preset thumbnails painted from the user's own photo, shown one by one as each is painted.
 *
 * The gallery (presets.js) starts with the server's sample thumbnails; once a photo is loaded, each preset of
 * the chosen painter is asked for in turn (GET /api/v1/images/{id}/thumbnails/{painter}/{preset}.png, painted
 * small by the server and kept there), and its card's picture is replaced as soon as it arrives. Answers are
 * kept here per photo, painter, preset and size too, so switching painters back and forth asks nothing
 * again. Loading stops when the photo or the painter changes (`cancel`).
 */

import { el, loadImage } from './dom.js';

const cache = new Map(); // "image|painter|preset|maxSize" -> object URL

/** Thumbnails asked for at once: one, so the user's own preview is not kept waiting behind them. */
const AT_ONCE = 1;
const RETRIED = new Set([429, 503]);
const RETRY_MS = 1500;
const MAX_RETRIES = 3;

/**
 * @param {HTMLElement} gallery the preset gallery (cards `.preset[data-preset]` with a `.preset-frame`)
 * @param {{api: ReturnType<import('./api.js').createApi>, imageId: string, painter: string,
 *          presets: {name: string, label: string}[], maxSize: number}} options
 * @returns {{cancel(): void, done: Promise<void>}}
 */
export function loadPhotoThumbnails(gallery, { api, imageId, painter, presets, maxSize }) {
  const controller = new AbortController();
  const queue = presets.map((p) => p);

  function show(name, url, img) {
    const frame = gallery.querySelector(`.preset[data-preset="${CSS.escape(name)}"] .preset-frame`);
    if (!frame) return;
    const thumb = el('img', {
      className: 'preset-thumb', src: url, alt: '', width: img.naturalWidth, height: img.naturalHeight,
      dataset: { source: 'photo' },
    });
    frame.replaceChildren(thumb);
  }

  async function fetchOne(name) {
    for (let attempt = 0; ; attempt += 1) {
      try {
        return (await api.photoThumbnail(imageId, painter, name, maxSize, { signal: controller.signal })).blob;
      } catch (err) {
        // A busy server (503, 429) is asked again a little later.
        if (!RETRIED.has(err.status) || attempt >= MAX_RETRIES) throw err;
        await new Promise((resolve) => { window.setTimeout(resolve, RETRY_MS * (attempt + 1)); });
        if (controller.signal.aborted) throw new DOMException('Aborted', 'AbortError');
      }
    }
  }

  async function one(preset) {
    const key = `${imageId}|${painter}|${preset.name}|${maxSize}`;
    let url = cache.get(key);
    if (!url) {
      url = URL.createObjectURL(await fetchOne(preset.name));
      cache.set(key, url);
    }
    const img = await loadImage(url);
    if (!controller.signal.aborted) show(preset.name, url, img);
  }

  async function worker() {
    while (queue.length && !controller.signal.aborted) {
      const preset = queue.shift();
      try {
        await one(preset);
      } catch (err) {
        if (err.name === 'AbortError') return;
        // A preset the server cannot paint small keeps its sample thumbnail.
      }
    }
  }

  const done = Promise.all(Array.from({ length: AT_ONCE }, worker)).then(() => {
    if (!controller.signal.aborted) gallery.dataset.thumbnails = 'photo';
  });
  gallery.dataset.thumbnails = 'loading';
  return { cancel: () => controller.abort(), done };
}
