/**
 * The message strip above the canvas: one aria-live region for everything the studio tells the person.
 *
 * Errors are announced assertively and stay until dismissed or replaced; information fades after a while.
 * A *minor* error is about a side view the studio refreshes by itself (the propagated map, the field
 * preview), which shows its own failure where it is drawn: it never replaces an error about something the
 * person asked for (a refused painting naming its parameter), however the two answers race.
 * The region stays in the document while empty (the stylesheet collapses it without `data-kind`), because
 * screen readers only announce changes to a live region that already exists.
 */

import { listen } from './events.js';

const INFO_TIMEOUT_MS = 6000;

/**
 * @param {{box: HTMLElement, text: HTMLElement, close: HTMLButtonElement}} elements
 * @returns {{info(msg: string): void, success(msg: string): void,
 *            error(msg: string, options?: {minor?: boolean}): boolean, clear(): void, destroy(): void}}
 *   `error` returns whether the message is shown (a minor one is not while another error is)
 */
export function createNotice({ box, text, close }) {
  let timer = 0;
  let shown = 0;
  let major = false; // an error that is not minor is shown

  function show(kind, message, { minor = false } = {}) {
    if (kind === 'error' && minor && major) return false;
    major = kind === 'error' && !minor;
    window.clearTimeout(timer);
    box.dataset.kind = kind;
    box.setAttribute('aria-live', kind === 'error' ? 'assertive' : 'polite');
    const ticket = ++shown;
    if (text.textContent === message) {
      // Emptying first makes a repeated identical message count as a change for screen readers.
      text.textContent = '';
      window.requestAnimationFrame(() => { if (ticket === shown) text.textContent = message; });
    } else {
      text.textContent = message;
    }
    if (kind !== 'error') timer = window.setTimeout(clear, INFO_TIMEOUT_MS);
    return true;
  }

  function clear() {
    shown += 1;
    major = false;
    window.clearTimeout(timer);
    text.textContent = '';
    delete box.dataset.kind;
  }

  const removeClose = listen(close, 'click', clear);

  return {
    info: (message) => { show('info', message); },
    success: (message) => { show('success', message); },
    error: (message, { minor = false } = {}) => show('error', message, { minor }),
    clear,
    destroy() {
      window.clearTimeout(timer);
      removeClose();
    },
  };
}
