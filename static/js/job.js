/**
 * A painting job: POST /api/v1/paintings, then GET /api/v1/paintings/{id} about every 300 ms until the job
 * is done, failed or cancelled; DELETE cancels it. `renderJob` draws a painting resource into the progress
 * panel and nothing else does.
 */

import { ApiError } from './api.js';

export const POLL_INTERVAL_MS = 300;
export const TERMINAL = new Set(['done', 'failed', 'cancelled']);
const MAX_POLL_FAILURES = 8;

function sleep(ms, signal) {
  return new Promise((resolve, reject) => {
    const timer = window.setTimeout(resolve, ms);
    signal.addEventListener('abort', () => {
      window.clearTimeout(timer);
      reject(new DOMException('Polling stopped', 'AbortError'));
    }, { once: true });
  });
}

/**
 * Start painting and follow the job to its end.
 *
 * @param {ReturnType<import('./api.js').createApi>} api
 * @param {object} request body of POST /api/v1/paintings
 * @param {{onUpdate: (painting: object) => void, interval?: number}} options
 * @returns {{done: Promise<object>, cancel: () => Promise<{deleted: boolean}>, stop: () => void}}
 *   `done` resolves with the last painting resource (any terminal status); `stop` ends polling only.
 */
export function startPainting(api, request, { onUpdate, interval = POLL_INTERVAL_MS }) {
  const controller = new AbortController();
  let current = null;
  let created;

  const done = (async () => {
    created = api.createPainting(request);
    current = await created;
    onUpdate(current);
    let failures = 0;
    while (!TERMINAL.has(current.status)) {
      await sleep(interval, controller.signal);
      try {
        current = await api.getPainting(current.id, { signal: controller.signal });
        failures = 0;
      } catch (err) {
        // A restarting server or a brief network loss should not lose the job; give up after a while.
        const transient = err instanceof ApiError && (err.status === 0 || err.status === 503);
        if (!transient || ++failures >= MAX_POLL_FAILURES) throw err;
        continue;
      }
      onUpdate(current);
    }
    return current;
  })();

  return {
    done,

    /** Ask the server to cancel; polling goes on and reports the "cancelled" status. */
    async cancel() {
      const painting = current ?? await created;
      const result = await api.deletePainting(painting.id);
      if (result.deleted) controller.abort(); // it had finished just before and is gone now
      return result;
    },

    stop: () => controller.abort(),
  };
}

function stageText(stage) {
  if (!stage) return '';
  const text = String(stage).replace(/[_-]+/g, ' ').trim();
  return text.charAt(0).toUpperCase() + text.slice(1);
}

/**
 * A short sentence for a painting's state, e.g. "Painting — Layer 2".
 *
 * @param {object} painting
 */
export function describeStatus(painting) {
  switch (painting.status) {
    case 'queued': return 'Queued, waiting for a worker';
    case 'running': return painting.stage ? `Painting — ${stageText(painting.stage)}` : 'Painting';
    case 'done': return 'Done';
    case 'cancelled': return 'Cancelled';
    case 'failed': return `Failed: ${painting.error?.message ?? 'the painting could not be made.'}`;
    default: return String(painting.status);
  }
}

/**
 * Show a painting resource in the progress panel.
 *
 * @param {{panel: HTMLElement, label: HTMLElement, percent: HTMLElement, progress: HTMLProgressElement,
 *          cancel: HTMLButtonElement}} view
 * @param {object|null} painting null hides the panel
 */
export function renderJob(view, painting) {
  if (!painting) {
    view.panel.hidden = true;
    return;
  }
  const fraction = painting.status === 'done' ? 1 : Math.min(1, Math.max(0, Number(painting.progress) || 0));
  const percent = Math.floor(fraction * 100);
  view.panel.hidden = false;
  view.panel.dataset.status = painting.status;
  view.progress.value = percent;
  view.progress.textContent = `${percent} %`;
  view.progress.setAttribute('aria-valuetext', `${percent} %, ${describeStatus(painting)}`);
  view.percent.textContent = `${percent} %`;
  const label = describeStatus(painting);
  if (view.label.textContent !== label) view.label.textContent = label;
  view.cancel.hidden = TERMINAL.has(painting.status);
}
