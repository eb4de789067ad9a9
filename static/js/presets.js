/**
 * The preset gallery of the chosen painter: one radio button per preset, shown as its thumbnail (painted by
 * the engine from a bundled sample photo, where the server paints one; else the label's initials) and its
 * name; the chosen preset's description is shown under the gallery. A painter without presets gets a line
 * that says so instead.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

function initials(label) {
  return label.split(/\s+/).filter(Boolean).slice(0, 2).map((word) => word[0]).join('').toUpperCase();
}

/**
 * Render the gallery.
 *
 * @param {HTMLElement} container the radiogroup element; its contents are replaced
 * @param {Array<{name: string, label: string, description: string, source?: string,
 *                 thumbnail_url?: string|null}>} presets
 * @param {{selected: string|null, onSelect: (name: string) => void, empty?: string}} options
 *   `empty`: the line shown when there are no presets
 * @returns {{select(name: string): void, destroy(): void}}
 */
export function createPresetGallery(container, presets, { selected, onSelect, empty = 'No presets.' }) {
  const description = el('p', { className: 'preset-description', id: 'preset-description' });
  if (!presets.length) {
    container.replaceChildren(el('p', { className: 'hint preset-none', textContent: empty }));
    return { select: () => {}, destroy: () => {} };
  }
  const inputs = new Map();
  const removers = [];

  const list = el('div', { className: 'preset-grid' });
  for (const preset of presets) {
    const input = el('input', {
      type: 'radio', name: 'preset', value: preset.name, className: 'preset-radio',
      'aria-describedby': 'preset-description',
    });
    const fallback = el('span', { className: 'preset-fallback', 'aria-hidden': 'true', textContent: initials(preset.label) });
    let thumb = fallback;
    if (preset.thumbnail_url) {
      const img = el('img', {
        className: 'preset-thumb', src: preset.thumbnail_url, alt: '', loading: 'lazy', decoding: 'async',
        width: 96, height: 96,
      });
      removers.push(listen(img, 'error', () => img.replaceWith(fallback)));
      thumb = img;
    }
    const card = el('label', { className: 'preset', title: preset.description, dataset: { preset: preset.name } }, [
      input,
      el('span', { className: 'preset-frame' }, [thumb]),
      el('span', { className: 'preset-name', textContent: preset.label }),
    ]);
    removers.push(listen(input, 'change', () => {
      if (input.checked) {
        show(preset.name);
        onSelect(preset.name);
      }
    }));
    inputs.set(preset.name, input);
    list.append(card);
  }
  container.replaceChildren(list, description);

  function show(name) {
    const preset = presets.find((p) => p.name === name);
    if (!preset) return;
    inputs.get(name).checked = true;
    description.textContent = preset.source
      ? `${preset.description} (${preset.source})` : preset.description;
  }

  show(inputs.has(selected) ? selected : presets[0]?.name);

  return {
    /** Check a preset without telling `onSelect` (the caller already knows). */
    select: show,
    destroy: combine(removers),
  };
}
