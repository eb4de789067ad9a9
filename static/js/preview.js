/**
 * The instant preview: a small painting of the current settings on the canvas, soon after each change.
 *
 * `schedule()` is called on every change of the settings; after PREVIEW_DEBOUNCE_MS of quiet the current
 * painting request (`getRequest()`, the body Paint would send) goes to POST /api/v1/previews with this page's
 * session id, so the server drops the older preview of the same page (`superseded`). The request before is
 * aborted here (AbortController), and an answer that is not the newest is never shown: a stale preview cannot
 * cover a newer one. The preview is painted at PREVIEW_SIZE px standing for a painting of the request's
 * `max_size` (the server scales sizes in pixels), and shown enlarged where the painting goes, with a
 * "Preview" badge, until the full painting of Paint replaces it (`showFull()`).
 *
 * State for tests and measurements is on the stage canvas: `data-preview` ("none", "pending", "shown",
 * "full", "refused": the badge then says why), `data-preview-seq` (the number of the shown one), `data-preview-for` (the changed parameters it
 * was painted with, as JSON) and `data-preview-ms` (milliseconds from the change to the preview on screen).
 */

import { loadImage } from './dom.js';

export const PREVIEW_DEBOUNCE_MS = 200;
/** A busy server (503, 429) is asked again after RETRY_MS, at most MAX_RETRIES times for one change. */
const RETRIED = new Set([429, 503]);
const RETRY_MS = 1000;
const MAX_RETRIES = 3;
/** Longest side of a preview in pixels (the server's PREVIEW_SIZE). */
export const PREVIEW_SIZE = 320;

function sessionId() {
  const bytes = window.crypto.getRandomValues(new Uint8Array(12));
  return Array.from(bytes, (b) => b.toString(16).padStart(2, '0')).join('');
}

/**
 * @param {{api: ReturnType<import('./api.js').createApi>, viewer: ReturnType<import('./viewer.js').createViewer>,
 *          stage: HTMLCanvasElement, badge: HTMLElement, getRequest: () => object|null,
 *          onShow?: () => void, onError?: (err: Error) => void}} options
 *   `getRequest`: the painting request of the current settings, or null when there is nothing to preview
 */
export function createPreview({ api, viewer, stage, badge, getRequest, onShow = () => {}, onError = () => {} }) {
  const session = sessionId();
  let timer = 0;
  let controller = null;
  let seq = 0;
  let changedAt = 0;
  let url = null; // the object URL of the preview shown
  let enabled = true;
  let retries = 0;

  function mark(status) {
    stage.dataset.preview = status;
  }
  mark('none');

  function abort() {
    window.clearTimeout(timer);
    timer = 0;
    controller?.abort();
    controller = null;
  }

  function hideBadge() {
    badge.hidden = true;
  }

  async function run() {
    timer = 0;
    const request = enabled ? getRequest() : null;
    if (!request) return;
    controller?.abort();
    const mine = new AbortController();
    controller = mine;
    const number = ++seq;
    const started = changedAt;
    mark('pending');
    badge.hidden = false;
    badge.textContent = 'Preview…';
    try {
      const { blob } = await api.createPreview({ ...request, session, size: PREVIEW_SIZE }, { signal: mine.signal });
      if (number !== seq) return; // a newer one was asked for meanwhile
      const next = URL.createObjectURL(blob);
      const img = await loadImage(next);
      if (number !== seq || mine.signal.aborted) {
        URL.revokeObjectURL(next);
        return;
      }
      if (url) URL.revokeObjectURL(url);
      url = next;
      viewer.setPainting(img);
      controller = null;
      mark('shown');
      stage.dataset.previewSeq = String(number);
      stage.dataset.previewFor = JSON.stringify(request.params ?? request.style ?? {});
      stage.dataset.previewMs = String(Math.round(performance.now() - started));
      badge.textContent = `Preview · ${img.naturalWidth} × ${img.naturalHeight} px · Paint for full size`;
      onShow();
    } catch (err) {
      if (err.name === 'AbortError' || number !== seq) return;
      controller = null;
      if (err.code === 'superseded') return;
      if (RETRIED.has(err.status) && retries < MAX_RETRIES) {
        // Busy: the same settings again in a moment, unless they change first.
        retries += 1;
        timer = window.setTimeout(run, RETRY_MS);
        return;
      }
      mark('refused');
      // Settings the server cannot paint say why (Paint would be refused the same way); a preview that
      // would take too long says to paint instead.
      badge.textContent = err.status === 422 ? `No preview: ${err.message}` : 'No preview right now.';
      onError(err);
    }
  }

  return {
    /** The settings changed: preview them after a short quiet spell. */
    schedule() {
      changedAt = performance.now();
      retries = 0;
      window.clearTimeout(timer);
      timer = window.setTimeout(run, PREVIEW_DEBOUNCE_MS);
    },

    /** The full painting is on the canvas now: drop any preview on its way. */
    showFull() {
      abort();
      seq += 1; // an answer already on its way is not shown
      mark('full');
      hideBadge();
    },

    /** Nothing to preview (no photo, a cleared result). */
    clear() {
      abort();
      seq += 1;
      mark('none');
      hideBadge();
    },

    /** Turn previews on or off (off: nothing is sent). */
    setEnabled(on) {
      enabled = Boolean(on);
      if (!enabled) this.clear();
    },

    get session() {
      return session;
    },

    destroy() {
      abort();
      if (url) URL.revokeObjectURL(url);
    },
  };
}
