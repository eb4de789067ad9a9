/**
 * The scope switch of the Style card: what the style controls edit, always in view.
 *
 * "Whole picture" edits the painting's own style; with a region selected (on the photo or in the Regions
 * list) the controls edit that region's style instead, and the switch says so. The last region chosen stays
 * on the switch after going back to the whole picture, so one click returns to it.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

/**
 * @param {HTMLElement} container its contents are replaced
 * @param {{onWhole: () => void, onRegion: (name: string) => void}} actions
 *   `onWhole`: the user chose the whole picture; `onRegion`: the user chose the region `name` again
 * @returns {{update: (scope: {selected: string[], exists: (name: string) => boolean, used: boolean}) => void,
 *            destroy: () => void}}
 */
export function createScope(container, { onWhole, onRegion }) {
  const whole = el('button', {
    type: 'button', className: 'scope-button', id: 'scope-whole', 'aria-pressed': 'true',
    textContent: 'Whole picture',
  });
  const region = el('button', {
    type: 'button', className: 'scope-button', id: 'scope-region', 'aria-pressed': 'false', hidden: true,
    textContent: 'Region', title: 'Edit the style of this region',
  });
  const note = el('p', { className: 'help scope-note', id: 'scope-note', 'aria-live': 'polite' });
  container.replaceChildren(
    el('div', { className: 'scope-switch', role: 'group', 'aria-label': 'What the style controls edit' }, [
      el('span', { className: 'scope-label', textContent: 'Editing' }), whole, region,
    ]),
    note,
  );
  let last = null; // the region shown on the switch (the selected one, or the one selected last)

  function update({ selected, exists, used }) {
    if (selected.length) last = selected[0];
    else if (last !== null && (!used || !exists(last))) last = null;
    const inRegion = selected.length > 0;
    whole.setAttribute('aria-pressed', inRegion ? 'false' : 'true');
    region.hidden = last === null;
    region.setAttribute('aria-pressed', inRegion ? 'true' : 'false');
    region.textContent = selected.length > 1 ? `${last} + ${selected.length - 1} more` : (last ?? 'Region');
    container.dataset.scope = inRegion ? 'region' : 'whole';
    note.textContent = inRegion
      ? `Presets and parameters now change ${selected.length > 1 ? 'the selected regions' : last} only. `
        + 'Escape or “Whole picture” goes back.'
      : 'Presets and parameters change the whole picture; regions without a style of their own follow it.';
  }

  const remove = combine([
    listen(whole, 'click', () => {
      if (whole.getAttribute('aria-pressed') !== 'true') onWhole();
    }),
    listen(region, 'click', () => {
      if (last !== null && region.getAttribute('aria-pressed') !== 'true') onRegion(last);
    }),
  ]);
  update({ selected: [], exists: () => false, used: true });
  return { update, destroy: remove };
}
