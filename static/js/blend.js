/**
 * The blend-with-photo slider of the result: how much of the photo shows through the painting on the canvas
 * (0 % the painting alone, 100 % the photo). Drawn by the viewer in the browser (`setBlend`), no request.
 */

import { listen } from './events.js';

/**
 * @param {{slider: HTMLInputElement, output: HTMLOutputElement|HTMLElement}} elements
 * @param {{setBlend: (fraction: number) => void}} viewer
 * @returns {{reset(): void, destroy(): void}}
 */
export function createBlend({ slider, output }, viewer) {
  function apply() {
    const photo = Math.min(100, Math.max(0, Number(slider.value) || 0));
    const text = photo === 0 ? 'Painting only' : `${photo} % photo`;
    output.textContent = text;
    slider.setAttribute('aria-valuetext', text);
    viewer.setBlend(photo / 100);
  }
  const remove = listen(slider, 'input', apply);
  apply();
  return {
    /** Back to the painting alone (a new painting starts unblended). */
    reset() {
      slider.value = '0';
      apply();
    },
    destroy: remove,
  };
}
