/**
 * The propagated map: one style parameter across the photo as the region styles propagate into it
 * (POST /images/{id}/style-map), drawn over the photo with a legend of its range. It follows the styles,
 * debounced.
 */

import { stylesById } from './state.js';

const STYLE_MAP_DEBOUNCE_MS = 250;

/**
 * @param {object} state the panel's state (state.js)
 * @param {{api: ReturnType<import('../api.js').createApi>, pictures: ReturnType<import('./drawing.js').createPictures>,
 *          ui: ReturnType<import('./panel.js').buildPanel>, stage: HTMLCanvasElement,
 *          overlay: ReturnType<import('../overlay.js').createOverlay>,
 *          notice: ReturnType<import('../notice.js').createNotice>,
 *          baseStyle: () => {preset?: string, style?: object}}} parts
 *   `baseStyle`: the whole picture's preset and changed values, which regions without a style inherit
 */
export function createStyleMap(state, { api, pictures, ui, stage, overlay, notice, baseStyle }) {
  let timer = 0;
  let ticket = 0; // the latest map asked for; older answers are dropped

  async function load() {
    const styles = stylesById(state);
    if (!state.segmentation || !Object.keys(styles).length || !state.showMap) return;
    const wanted = ++ticket;
    const asked = state.resets; // a reset (new photo, regions removed) since makes the answer moot
    const current = () => wanted === ticket && asked === state.resets;
    const param = ui.mapParam.value;
    try {
      const { blob, response } = await api.requestBlob('POST', `/images/${encodeURIComponent(state.image.id)}/style-map`, {
        json: {
          ...baseStyle(), segmentation_id: state.segmentation.id, styles, param, max_size: 512,
          ...(state.feather ? { feather: state.feather } : {}),
        },
      });
      const bitmap = await createImageBitmap(blob);
      if (!current() || !state.showMap) return;
      pictures.map = bitmap;
      const low = Number(response.headers.get('X-Range-Min'));
      const high = Number(response.headers.get('X-Range-Max'));
      const label = ui.mapParam.selectedOptions[0]?.textContent ?? param;
      ui.mapLegend.classList.remove('is-error');
      ui.mapLegend.textContent = Number.isFinite(low) && Number.isFinite(high)
        ? `${label}: dark ${+low.toFixed(3)} to bright ${+high.toFixed(3)}.` : label;
      stage.dataset.styleMap = param;
      overlay.redraw();
    } catch (err) {
      if (!current()) return;
      // Shown by the map itself; in the notice only when no error about the painting is there (minor).
      const message = `The map of ${param} could not be shown: ${err.message}`;
      ui.mapLegend.classList.add('is-error');
      ui.mapLegend.textContent = message;
      notice.error(message, { minor: true });
    }
  }

  /** Ask for the map again once the changes have settled. */
  function schedule() {
    window.clearTimeout(timer);
    timer = window.setTimeout(load, STYLE_MAP_DEBOUNCE_MS);
  }

  /** Show the map (it is loaded) or hide it (and its legend). */
  function setShown(on) {
    state.showMap = on;
    ui.showMap.checked = on;
    if (on) schedule();
    else {
      pictures.map = null;
      ui.mapLegend.classList.remove('is-error');
      ui.mapLegend.textContent = '';
      overlay.redraw();
    }
  }

  return { setShown, schedule, destroy: () => window.clearTimeout(timer) };
}
