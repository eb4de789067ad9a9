/**
 * Small DOM helpers shared by the view modules.
 */

/**
 * Create an element with attributes and children.
 *
 * Attributes whose value is `false`, `null` or `undefined` are left out; `true` sets an empty attribute.
 * `className`, `textContent` and `dataset` are applied as properties.
 *
 * @param {string} tag
 * @param {Record<string, any>} [attrs]
 * @param {Array<Node|string|null|undefined>} [children]
 * @returns {HTMLElement}
 */
export function el(tag, attrs = {}, children = []) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === false || value === null || value === undefined) continue;
    if (key === 'className') node.className = value;
    else if (key === 'textContent') node.textContent = value;
    else if (key === 'dataset') Object.assign(node.dataset, value);
    else node.setAttribute(key, value === true ? '' : String(value));
  }
  for (const child of children) {
    if (child === null || child === undefined) continue;
    node.append(child);
  }
  return node;
}

/**
 * Load an image from a URL.
 *
 * @param {string} url
 * @returns {Promise<HTMLImageElement>} resolves once decoded, rejects with a readable Error
 */
export function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.decoding = 'async';
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`The image at ${url} could not be loaded.`));
    img.src = url;
  });
}

/**
 * Look up elements by id and fail loudly if the page lacks one.
 *
 * @param {string[]} ids
 * @returns {Record<string, HTMLElement>} keyed by id with dashes turned into camelCase
 */
export function byIds(ids) {
  const out = {};
  for (const id of ids) {
    const node = document.getElementById(id);
    if (!node) throw new Error(`The editor page has no element #${id}.`);
    out[id.replace(/-([a-z])/g, (_, c) => c.toUpperCase())] = node;
  }
  return out;
}

/**
 * Format a number of seconds for people: "40 ms", "1.8 s", "12 s", "2 min 5 s".
 *
 * @param {number} seconds
 * @returns {string}
 */
export function formatSeconds(seconds) {
  if (!Number.isFinite(seconds)) return '–';
  if (seconds < 1) return `${Math.max(1, Math.round(seconds * 1000))} ms`;
  if (seconds < 10) return `${seconds.toFixed(1)} s`;
  if (seconds < 60) return `${Math.round(seconds)} s`;
  const minutes = Math.floor(seconds / 60);
  return `${minutes} min ${Math.round(seconds - minutes * 60)} s`;
}

/**
 * Format a byte count: "820 KB", "12.5 MB".
 *
 * @param {number} bytes
 * @returns {string}
 */
export function formatBytes(bytes) {
  if (bytes < 1024) return `${bytes} bytes`;
  if (bytes < 1024 * 1024) return `${Math.round(bytes / 1024)} KB`;
  return `${(bytes / (1024 * 1024)).toFixed(1)} MB`;
}
