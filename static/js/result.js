/**
 * The finished painting: its card in the side panel (preview, downloads PNG/SVG/JSON, facts) and the
 * before/after compare slider over the canvas, which moves the viewer's split.
 */

import { el, formatSeconds, loadImage } from './dom.js';
import { listen } from './events.js';

function secondsBetween(start, end) {
  const a = Date.parse(start);
  const b = Date.parse(end);
  return Number.isFinite(a) && Number.isFinite(b) ? (b - a) / 1000 : NaN;
}

/**
 * `painterly-<preset or painter>-<seed>`: the stem of the names the server's Content-Disposition gives
 * (server/paintings/renders.py `file_name`), so a saved file is named the same whichever way it is saved.
 */
export function fileStem(painting) {
  const { preset, painter, seed } = painting.parameters ?? {};
  const slug = String(preset || painter || 'painting').toLowerCase().replace(/[^a-z0-9]+/g, '-')
    .replace(/^-+|-+$/g, '') || 'painting';
  return `painterly-${slug}${Number.isInteger(seed) ? `-${seed}` : ''}`;
}

/**
 * The compare slider: a native range input (keyboard, screen readers) laid over the canvas.
 *
 * @param {{container: HTMLElement, slider: HTMLInputElement}} elements
 * @param {{setSplit: (fraction: number) => void}} viewer
 * @returns {{show(on: boolean): void, destroy(): void}}
 */
export function createCompare({ container, slider }, viewer) {
  function apply() {
    const photo = Number(slider.value);
    slider.setAttribute('aria-valuetext', `${photo} % photo, ${100 - photo} % painting`);
    viewer.setSplit(photo / 100);
  }
  const remove = listen(slider, 'input', apply);
  apply();
  return {
    show(on) {
      container.hidden = !on;
    },
    destroy: remove,
  };
}

/**
 * @param {{empty: HTMLElement, body: HTMLElement, image: HTMLImageElement, caption: HTMLElement,
 *          png: HTMLAnchorElement, svg: HTMLAnchorElement, json: HTMLAnchorElement, facts: HTMLElement}} view
 */
export function createResultView(view) {
  let shownId = null;

  return {
    /**
     * Show a finished painting.
     *
     * @param {object} painting a painting resource with status "done"
     * @param {{presetLabel?: string}} [info]
     * @returns {Promise<HTMLImageElement>} the painting, loaded, for the canvas
     */
    async show(painting, { presetLabel } = {}) {
      shownId = painting.id;
      const { links = {}, parameters = {} } = painting;
      const image = await loadImage(links.png);
      if (shownId !== painting.id) return image; // another result was asked for meanwhile

      const stem = fileStem(painting);
      view.image.src = image.src;
      view.image.alt = `Painting in the ${presetLabel || parameters.preset || 'chosen'} style, `
        + `${image.naturalWidth} × ${image.naturalHeight} pixels`;
      view.image.width = image.naturalWidth;
      view.image.height = image.naturalHeight;
      view.caption.textContent = `${presetLabel || parameters.preset || 'Painting'} · `
        + `${image.naturalWidth} × ${image.naturalHeight} px`;
      const downloads = [[view.png, links.png, 'png'], [view.svg, links.svg, 'svg'], [view.json, links.strokes, 'json']];
      for (const [anchor, href, ext] of downloads) {
        anchor.href = href;
        anchor.download = `${stem}.${ext}`;
        anchor.setAttribute('aria-label', `Download the painting as ${ext.toUpperCase()}`);
      }
      view.json.setAttribute('aria-label', 'Download the strokes as JSON');

      const timings = painting.timings && typeof painting.timings === 'object' ? painting.timings : null;
      // "total" is the engine's own time; "server_*" entries are the server's decode and encode work.
      const engineSeconds = timings ? Number(timings.total ?? Object.entries(timings)
        .filter(([stage]) => !stage.startsWith('server_'))
        .reduce((sum, [, t]) => sum + (Number(t) || 0), 0)) : NaN;
      const facts = [
        ['Seed', Number.isInteger(parameters.seed) ? String(parameters.seed) : '–'],
        ['Strokes', Number.isInteger(painting.stroke_count) ? painting.stroke_count.toLocaleString() : '–'],
        ['Order', parameters.ordering ?? '–'],
        ['Lighting', parameters.lighting === false ? 'off' : 'on'],
        ['Time', formatSeconds(secondsBetween(painting.started_at ?? painting.created_at, painting.finished_at))],
      ];
      if (Number.isFinite(engineSeconds)) facts.push(['Engine', formatSeconds(engineSeconds)]);
      view.facts.replaceChildren(...facts.flatMap(([term, value]) => [
        el('dt', { textContent: term }), el('dd', { textContent: value }),
      ]));

      view.empty.hidden = true;
      view.body.hidden = false;
      return image;
    },

    clear() {
      shownId = null;
      view.body.hidden = true;
      view.empty.hidden = false;
      view.image.removeAttribute('src');
      for (const anchor of [view.png, view.svg, view.json]) anchor.removeAttribute('href');
    },

    get shownId() {
      return shownId;
    },
  };
}
