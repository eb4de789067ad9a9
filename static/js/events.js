/**
 * Event helpers: every listener set up here hands back the function that removes it.
 */

/**
 * Add an event listener and return its remover.
 *
 * @param {EventTarget} target
 * @param {string} type
 * @param {(event: Event) => void} handler
 * @param {AddEventListenerOptions|boolean} [options]
 * @returns {() => void} removes the listener again
 */
export function listen(target, type, handler, options) {
  target.addEventListener(type, handler, options);
  return () => target.removeEventListener(type, handler, options);
}

/**
 * Join several removers into one; calling it runs each once, last added first.
 *
 * @param {Array<() => void>} removers
 * @returns {() => void}
 */
export function combine(removers) {
  const pending = [...removers];
  return () => {
    while (pending.length) pending.pop()();
  };
}
