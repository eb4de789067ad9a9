/**
 * The page's keyboard rules that no single panel owns.
 *
 * - Enter in a field of the paint form never starts a painting (browsers submit a form on Enter in any of
 *   its inputs): it commits the value instead. Only the Paint button (clicked, or Enter / Space on it)
 *   and Ctrl+Enter (Cmd+Enter) anywhere paint.
 * - Escape deselects, wherever the focus is, except while typing in a text field (there it is the field's).
 */

import { listen, combine } from './events.js';

const TYPED = new Set(['text', 'search', 'email', 'url', 'tel', 'password', 'number']);

/** Whether Escape or Enter belongs to the element: a field one types into. */
export function isTyping(target) {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable || target.tagName === 'TEXTAREA') return true;
  return target.tagName === 'INPUT' && TYPED.has(target.type);
}

/**
 * @param {{form: HTMLFormElement, paintButton: HTMLButtonElement, onEscape: () => boolean}} parts
 *   `onEscape` deselects and says whether there was anything to deselect
 * @returns {() => void} removes the listeners
 */
export function setupKeys({ form, paintButton, onEscape }) {
  return combine([
    listen(form, 'keydown', (event) => {
      if (event.key !== 'Enter' || event.ctrlKey || event.metaKey) return;
      const { target } = event;
      if (!(target instanceof HTMLInputElement) || target.type === 'submit' || target.type === 'button') return;
      event.preventDefault(); // no implicit submission
      // What Enter would have committed is committed: the controls listen to "change".
      target.dispatchEvent(new Event('change', { bubbles: true }));
    }),
    listen(document, 'keydown', (event) => {
      if (event.defaultPrevented) return;
      if (event.key === 'Enter' && (event.ctrlKey || event.metaKey)) {
        event.preventDefault();
        if (!paintButton.disabled) form.requestSubmit(paintButton);
      } else if (event.key === 'Escape' && !isTyping(event.target) && onEscape()) {
        event.preventDefault();
      }
    }),
  ]);
}
