/**
 * Export of the shown painting: PNG, JPEG or WebP, at its size or re-rendered from its strokes at 2x or 4x
 * for print. A re-render is built by a worker first (the server answers 202 with Retry-After; `api.fetchExport`
 * waits); the file is saved under the name the server gives (`painterly-<preset>-<seed>-2x.png`).
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

/** Save a Blob under `filename` (an object URL behind a temporary link). */
export function saveBlob(blob, filename) {
  const url = URL.createObjectURL(blob);
  const link = el('a', { href: url, download: filename, hidden: true });
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

const FORMATS = [['png', 'PNG'], ['jpeg', 'JPEG'], ['webp', 'WebP']];
const SCALES = [[1, 'Actual size'], [2, '2× (print)'], [4, '4× (print)']];

/**
 * Build the export controls into `root`.
 *
 * @param {HTMLElement} root an empty container in the result card
 * @param {object} api the client of api.js
 * @param {{notice: {info(m: string): void, success(m: string): void, error(m: string): void}}} options
 * @returns {{show(painting: object|null): void, destroy(): void}}
 */
export function createExport(root, api, { notice }) {
  const format = el('select', { id: 'export-format', 'aria-label': 'Export format' },
    FORMATS.map(([value, label]) => el('option', { value, textContent: label })));
  const scale = el('select', { id: 'export-scale', 'aria-label': 'Export size' },
    SCALES.map(([value, label]) => el('option', { value: String(value), textContent: label })));
  const button = el('button', { type: 'button', className: 'button button-secondary', id: 'export-download',
    textContent: 'Export' });
  const status = el('p', { className: 'hint', id: 'export-status', role: 'status' });
  root.replaceChildren(el('div', { className: 'export-row' }, [format, scale, button]), status);
  root.hidden = true;

  let painting = null;
  let controller = null;

  function describe() {
    if (!painting) return;
    const factor = Number(scale.value);
    const { width, height } = painting;
    status.textContent = Number.isInteger(width) && Number.isInteger(height)
      ? `${width * factor} × ${height * factor} px${factor > 1 ? ', re-rendered from the strokes' : ''}` : '';
  }

  async function download() {
    if (!painting) return;
    controller?.abort();
    controller = new AbortController();
    const shown = painting;
    const query = new URLSearchParams({ format: format.value, scale: scale.value });
    button.disabled = true;
    status.textContent = 'Preparing the file…';
    try {
      const { blob, filename } = await api.fetchExport(`${shown.links.export}?${query}`, {
        signal: controller.signal,
        onBuilding: () => { status.textContent = `Rendering at ${scale.value}× on the server…`; },
      });
      saveBlob(blob, filename ?? `painting.${format.value}`);
      status.textContent = `Saved ${filename}.`;
    } catch (err) {
      if (err.name === 'AbortError') return;
      status.textContent = '';
      notice.error(`The export failed: ${err.message}`);
    } finally {
      button.disabled = false;
    }
  }

  const remove = combine([
    listen(button, 'click', download),
    listen(scale, 'change', describe),
  ]);

  return {
    show(next) {
      controller?.abort();
      painting = next && next.links?.export ? next : null;
      root.hidden = !painting;
      // Print sizes re-render the strokes: only for a painter whose strokes do (not oil, dots or tiles).
      const rerenders = painting?.replayable !== false;
      for (const option of scale.options) option.disabled = option.value !== '1' && !rerenders;
      if (!rerenders) scale.value = '1';
      button.disabled = false;
      describe();
    },
    destroy() {
      controller?.abort();
      remove();
    },
  };
}
