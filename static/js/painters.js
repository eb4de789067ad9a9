/**
 * The painters the studio offers, and the picker that chooses one above the presets.
 *
 * Everything about a painter comes from the registry (GET /api/v1/painters): its label, description and
 * source, its parameters (params.js builds the controls from them), its presets, and the options it takes
 * (`ordering`, `lighting`, `regions`, `field`, `style_map`), which decide which panels and request fields
 * apply to it. Nothing here knows a painter or a parameter by name, but one: a server without the registry
 * (404 on /painters) still has GET /api/v1/presets, the layered painter's presets and parameters; the
 * studio then offers that one painter and paints with that server's request shape (`preset` + `style`).
 */

import { ApiError } from './api.js';
import { el } from './dom.js';
import { listen } from './events.js';

/** The painter GET /api/v1/presets describes: the one painter of a server without the registry. */
export const PRESETS_PAINTER = 'layered';

/** Every option a painter may take; the layered painter of a server without the registry takes them all. */
export const OPTIONS = ['field', 'lighting', 'ordering', 'regions', 'style_map'];

function defaultsOf(parameters) {
  return Object.fromEntries(parameters.map((p) => [p.name, p.default]));
}

/** A preset with its full parameters as `params` and its thumbnail's URL when the server paints one. */
function presetOf(preset, thumbnails) {
  return {
    ...preset,
    params: preset.params ?? preset.style ?? {},
    thumbnail_url: preset.thumbnail_url ?? thumbnails.get(preset.name) ?? null,
  };
}

function painterOf(painter, thumbnails) {
  const parameters = Array.isArray(painter.parameters) ? painter.parameters : [];
  return {
    ...painter,
    parameters,
    defaults: painter.defaults ?? defaultsOf(parameters),
    presets: (Array.isArray(painter.presets) ? painter.presets : [])
      .map((preset) => presetOf(preset, painter.name === PRESETS_PAINTER ? thumbnails : new Map())),
    options: Array.isArray(painter.options) ? painter.options : [],
  };
}

/**
 * Load the painters: the registry, with the thumbnails of the presets GET /api/v1/presets paints.
 *
 * @param {ReturnType<import('./api.js').createApi>} api
 * @returns {Promise<{painters: object[], registry: boolean}>} `registry` is false for a server without
 *   GET /api/v1/painters, whose one painter is built from GET /api/v1/presets
 */
export async function loadPainters(api) {
  const [listed, presets] = await Promise.allSettled([api.listPainters(), api.listPresets()]);
  const thumbnails = new Map(presets.status === 'fulfilled'
    ? (presets.value.presets ?? []).filter((p) => p.thumbnail_url).map((p) => [p.name, p.thumbnail_url]) : []);
  if (listed.status === 'fulfilled') {
    const painters = (listed.value?.painters ?? []).map((p) => painterOf(p, thumbnails));
    if (!painters.length) throw new Error('The server offers no painters.');
    return { painters, registry: true };
  }
  const missing = listed.reason instanceof ApiError && listed.reason.status === 404;
  if (!missing) throw listed.reason;
  if (presets.status === 'rejected') throw presets.reason;
  const parameters = presets.value.parameters ?? [];
  const layered = painterOf({
    name: PRESETS_PAINTER, label: 'Layered strokes', description: '', source: '', parameters,
    presets: presets.value.presets ?? [], options: OPTIONS,
  }, thumbnails);
  if (!layered.presets.length) throw new Error('The server offers no presets.');
  return { painters: [layered], registry: false };
}

/** Whether a painter takes an option (one of OPTIONS). */
export const takes = (painter, option) => Boolean(painter?.options.includes(option));

/**
 * What a painting or a choice is called for people: its preset's label, or else its painter's.
 *
 * @param {object[]} painters
 * @param {string|null|undefined} painterName null: the painter of a request without one
 * @param {string|null|undefined} presetName
 */
export function styleLabel(painters, painterName, presetName) {
  const painter = painters.find((p) => p.name === (painterName ?? PRESETS_PAINTER));
  const preset = painter?.presets.find((p) => p.name === presetName);
  return preset?.label ?? painter?.label ?? presetName ?? painterName ?? 'Painting';
}

/**
 * The painter picker: a select of the painters' labels, with the chosen one's description under it.
 *
 * @param {{select: HTMLSelectElement, description: HTMLElement}} view
 * @param {object[]} painters
 * @param {{selected: string, onSelect: (name: string) => void}} options told of a choice made by the person
 * @returns {{select(name: string): void, destroy(): void}} `select` shows a painter without telling `onSelect`
 */
export function createPainterPicker({ select, description }, painters, { selected, onSelect }) {
  select.replaceChildren(...painters.map((p) => el('option', { value: p.name, textContent: p.label })));
  select.disabled = painters.length < 2;

  function show(name) {
    const painter = painters.find((p) => p.name === name);
    if (!painter) return;
    select.value = name;
    const text = painter.description || '';
    description.textContent = painter.source ? `${text} (${painter.source})`.trim() : text;
  }

  show(selected);
  const remove = listen(select, 'change', () => {
    show(select.value);
    onSelect(select.value);
  });
  return { select: show, destroy: remove };
}

/**
 * Say plainly that the chosen painter does not use a panel, or that it does: the panel's body is out of
 * reach (inert and dimmed) with a note in its place, and its data is kept for painters that use it.
 *
 * @param {{card: HTMLElement, body: HTMLElement, note: HTMLElement}} panel
 * @param {boolean} used
 * @param {string} text what the person reads while it is not used
 */
export function showPanelUse({ card, body, note }, used, text) {
  card.classList.toggle('is-unused', !used);
  body.inert = !used;
  note.hidden = used;
  note.textContent = used ? '' : text;
}
