/**
 * The Regions panel's markup: the Automatic and Draw groups, the region list with its summary, and the
 * display toggles. `buildPanel` makes the controls once; `renderPanel` redraws the list, the summary and
 * which actions are possible from the panel's state.
 */

import { el } from '../dom.js';
import { listen, combine } from '../events.js';
import { regionList, styledCount } from './state.js';
import { TOOLS } from './tools.js';

const METHODS = [['mean_shift', 'Mean shift'], ['slic', 'SLIC superpixels'], ['felzenszwalb', 'Felzenszwalb graph']];

/** A region colour from the server ([r, g, b] floats 0..1 or bytes) as CSS. */
function cssColor(color) {
  if (!Array.isArray(color) || color.length < 3) return '#888';
  const scale = color.every((c) => c <= 1) ? 255 : 1;
  const [r, g, b] = color.map((c) => Math.round(Math.min(255, Math.max(0, c * scale))));
  return `rgb(${r}, ${g}, ${b})`;
}

/**
 * Replace the container's contents with the panel's controls.
 *
 * @param {HTMLElement} container
 * @param {{name: string, label: string}[]} parameters the style parameters a map can show
 * @returns the controls, by role
 */
export function buildPanel(container, parameters) {
  const ui = {
    method: el('select', { id: 'regions-method' },
      METHODS.map(([value, label]) => el('option', { value, textContent: label }))),
    granularity: el('input', {
      type: 'range', id: 'regions-granularity', min: 0, max: 1, step: 0.05, value: 0.5,
      'aria-valuetext': '0.5', 'aria-describedby': 'regions-granularity-help',
    }),
    granularityOut: el('output', { for: 'regions-granularity', className: 'regions-out', textContent: '0.50' }),
    segment: el('button', { type: 'button', className: 'button button-secondary', id: 'regions-segment', textContent: 'Segment' }),
    toolButtons: new Map(TOOLS.map((tool) => [tool.name, el('button', {
      type: 'button', className: 'tool-button', dataset: { tool: tool.name }, title: tool.help,
      'aria-pressed': 'false', textContent: tool.label,
    })])),
    toolHelp: el('p', { className: 'help', id: 'regions-tool-help', 'aria-live': 'polite' }),
    brushSize: el('input', {
      type: 'range', id: 'regions-brush-size', min: 1, max: 100, step: 1, value: 12, 'aria-valuetext': '12 px',
    }),
    brushOut: el('output', { for: 'regions-brush-size', className: 'regions-out', textContent: '12 px' }),
    undo: el('button', { type: 'button', className: 'link-button', id: 'regions-undo', textContent: 'Undo shape' }),
    merge: el('button', { type: 'button', className: 'link-button', id: 'regions-merge', textContent: 'Merge selected' }),
    clear: el('button', { type: 'button', className: 'link-button', id: 'regions-clear', textContent: 'Remove regions' }),
    summary: el('p', { className: 'hint', id: 'regions-summary', 'aria-live': 'polite' }),
    list: el('ul', { className: 'region-list', id: 'region-list', 'aria-label': 'Regions' }),
    showRegions: el('input', { type: 'checkbox', id: 'regions-show', checked: true }),
    showMap: el('input', { type: 'checkbox', id: 'regions-show-map' }),
    mapParam: el('select', { id: 'regions-map-param', 'aria-label': 'Parameter shown on the map' }),
    mapLegend: el('p', { className: 'help', id: 'regions-map-legend', 'aria-live': 'polite' }),
    feather: el('input', {
      type: 'range', id: 'regions-feather', min: 0, max: 32, step: 1, value: 0,
      'aria-valuetext': 'sharp', 'aria-describedby': 'regions-feather-help',
    }),
    featherOut: el('output', { for: 'regions-feather', className: 'regions-out', textContent: 'sharp' }),
  };

  container.replaceChildren(
    el('fieldset', { className: 'regions-group' }, [
      el('legend', { textContent: 'Automatic' }),
      el('div', { className: 'regions-grid' }, [
        el('label', { for: 'regions-method', textContent: 'Method' }), ui.method,
        el('label', { for: 'regions-granularity', textContent: 'Granularity' }),
        el('span', { className: 'regions-range' }, [ui.granularity, ui.granularityOut]),
      ]),
      el('p', { className: 'help', id: 'regions-granularity-help', textContent: 'Higher gives more, smaller regions.' }),
      ui.segment,
    ]),
    el('fieldset', { className: 'regions-group' }, [
      el('legend', { textContent: 'Draw' }),
      el('div', { className: 'tool-row', role: 'toolbar', 'aria-label': 'Region tools' }, [...ui.toolButtons.values()]),
      ui.toolHelp,
      el('div', { className: 'regions-grid' }, [
        el('label', { for: 'regions-brush-size', textContent: 'Brush' }),
        el('span', { className: 'regions-range' }, [ui.brushSize, ui.brushOut]),
      ]),
      el('div', { className: 'regions-actions' }, [ui.undo, ui.merge, ui.clear]),
    ]),
    ui.summary,
    ui.list,
    el('div', { className: 'regions-toggles' }, [
      el('label', { className: 'check' }, [ui.showRegions, ' Show regions']),
      el('label', { className: 'check' }, [ui.showMap, ' Show propagated map of']),
      ui.mapParam,
    ]),
    ui.mapLegend,
    el('div', { className: 'regions-grid' }, [
      el('label', { for: 'regions-feather', textContent: 'Soft borders' }),
      el('span', { className: 'regions-range' }, [ui.feather, ui.featherOut]),
    ]),
    el('p', {
      className: 'help', id: 'regions-feather-help',
      textContent: 'Blend the region styles over this many pixels of the painting across each border; '
        + 'sharp: each region stops at its border.',
    }),
  );
  fillMapParameters(ui, parameters);
  return ui;
}

/**
 * Offer the parameters of the chosen painter on the map; the one shown stays chosen when it is still there.
 *
 * @param {ReturnType<typeof buildPanel>} ui
 * @param {{name: string, label: string}[]} parameters
 */
export function fillMapParameters(ui, parameters) {
  const chosen = ui.mapParam.value;
  const same = ui.mapParam.options.length === parameters.length
    && parameters.every((p, i) => ui.mapParam.options[i].value === p.name);
  if (same) return;
  ui.mapParam.replaceChildren(...parameters.map((p) => el('option', { value: p.name, textContent: p.label })));
  if (parameters.some((p) => p.name === chosen)) ui.mapParam.value = chosen;
}

function describeStyle(state, name) {
  const entry = state.styles.get(name);
  if (!entry) return 'style from its neighbours';
  const edits = Object.keys(entry.style).length;
  return edits ? `${entry.preset} + ${edits} ${edits === 1 ? 'edit' : 'edits'}` : entry.preset;
}

/**
 * Redraw the region list and the summary, and enable the actions the state allows.
 *
 * @param {ReturnType<typeof buildPanel>} ui
 * @param {object} state the panel's state (state.js)
 * @param {{pick: (name: string, add: boolean) => void, clearStyle: (region: object) => void}} actions
 *   `pick`: a region's button was clicked (`add` with Shift, Ctrl or Cmd); `clearStyle`: its × was
 * @returns {() => void} removes the list's listeners
 */
export function renderPanel(ui, state, { pick, clearStyle }) {
  const removers = [];
  const items = regionList(state).map((region) => {
    const selected = state.selected.includes(region.name);
    const button = el('button', {
      type: 'button', className: 'region-button', 'aria-pressed': selected ? 'true' : 'false',
      dataset: { region: String(region.id) },
    }, [
      el('span', { className: 'region-swatch', style: `background: ${cssColor(region.color)}`, 'aria-hidden': 'true' }),
      el('span', { className: 'region-text' }, [
        el('span', { className: 'region-name', textContent: region.name }),
        el('span', { className: 'region-meta', textContent: describeStyle(state, region.name) }),
      ]),
    ]);
    removers.push(listen(button, 'click', (event) => pick(region.name, event.shiftKey || event.ctrlKey || event.metaKey)));
    const children = [button];
    if (state.styles.has(region.name)) {
      const clear = el('button', {
        type: 'button', className: 'icon-button region-clear', textContent: '×',
        'aria-label': `Remove the style of ${region.name}`, title: 'Remove its style',
      });
      removers.push(listen(clear, 'click', () => clearStyle(region)));
      children.push(clear);
    }
    return el('li', { className: 'region-item', dataset: { name: region.name } }, children);
  });
  ui.list.replaceChildren(...items);

  const count = regionList(state).length;
  const styled = styledCount(state);
  const over = state.base && state.segmentation?.id !== state.base.id ? ' (drawn over the automatic segmentation)' : '';
  ui.summary.textContent = !state.segmentation
    ? 'No regions: the whole photo is painted in one style. Segment it or draw a region.'
    : `${count} ${count === 1 ? 'region' : 'regions'}${over}, ${styled} with a style of ${styled === 1 ? 'its' : 'their'} own. `
      + 'Select one, then pick a style or change parameters.';
  ui.undo.disabled = !(state.mode === 'shapes' && state.shapes.length);
  ui.merge.disabled = state.selected.length < 2;
  ui.clear.disabled = !state.segmentation;
  ui.showMap.disabled = !styled;
  return combine(removers);
}
