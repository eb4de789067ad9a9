/**
 * Getting a photo in: the file chooser and drag-and-drop onto the canvas.
 *
 * `precheck` only stops what the server would certainly refuse (an empty file, a file over the server's
 * own size limit, a file the browser knows is not an image) so nothing is sent in vain. Everything else
 * goes to the server, and when it refuses, its message is the one shown.
 */

import { listen, combine } from './events.js';
import { formatBytes } from './dom.js';

/**
 * Return a readable reason why `file` cannot be a photo, or null when it may be sent.
 *
 * @param {File} file
 * @param {{maxBytes?: number}} [limits] `maxBytes` is the server's upload limit when known
 * @returns {string|null}
 */
export function precheck(file, { maxBytes } = {}) {
  if (file.size === 0) return `“${file.name}” is empty.`;
  if (maxBytes && file.size > maxBytes) {
    return `“${file.name}” is ${formatBytes(file.size)}; the server accepts files up to ${formatBytes(maxBytes)}.`;
  }
  if (file.type && !file.type.startsWith('image/')) {
    return `“${file.name}” is not an image (its type is ${file.type}). Choose a PNG, JPEG or WebP photo.`;
  }
  return null;
}

function hasFiles(event) {
  return Array.from(event.dataTransfer?.types ?? []).includes('Files');
}

/**
 * Wire the file input and the drop target.
 *
 * @param {{input: HTMLInputElement, dropTarget: HTMLElement, onFile: (file: File) => void}} options
 * @returns {() => void} removes every listener
 */
export function setupUpload({ input, dropTarget, onFile }) {
  let depth = 0; // dragenter/dragleave fire for every child, so count them
  const setActive = (active) => dropTarget.classList.toggle('is-drop-active', active);

  return combine([
    listen(input, 'change', () => {
      const file = input.files?.[0];
      // Clearing lets the same file be chosen again after a refusal.
      input.value = '';
      if (file) onFile(file);
    }),

    listen(dropTarget, 'dragenter', (event) => {
      if (!hasFiles(event)) return;
      event.preventDefault();
      depth += 1;
      setActive(true);
    }),
    listen(dropTarget, 'dragover', (event) => {
      if (!hasFiles(event)) return;
      event.preventDefault();
      event.dataTransfer.dropEffect = 'copy';
    }),
    listen(dropTarget, 'dragleave', () => {
      depth = Math.max(0, depth - 1);
      if (depth === 0) setActive(false);
    }),
    listen(dropTarget, 'drop', (event) => {
      if (!hasFiles(event)) return;
      event.preventDefault();
      depth = 0;
      setActive(false);
      const file = event.dataTransfer.files[0];
      if (file) onFile(file);
    }),

    // A file dropped next to the target would otherwise make the browser leave the studio to show it.
    listen(window, 'dragover', (event) => { if (hasFiles(event)) event.preventDefault(); }),
    listen(window, 'drop', (event) => { if (hasFiles(event)) event.preventDefault(); }),
  ]);
}
