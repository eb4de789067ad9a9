/**
 * The Salience panel (seed 000 §2.2): the salience map, the feature classes or one class's probability of
 * the photo as an overlay on the canvas, a brush to mark training examples by class (or "not salient") and train a named model, and,
 * for the salience painter, the genetic search with its fitness curves (best and mean per generation) and
 * the best painting so far while it runs.
 *
 * The brush paints labels into a Uint8Array at the photo's own size (0 unlabelled, 1 not salient, 2 + k
 * class k, the server's convention), never through canvas colours (antialiasing would invent labels); the
 * mask sent for training is a PNG whose red channel is the label and whose unlabelled pixels are transparent.
 */

import { el, loadImage } from './dom.js';
import { listen } from './events.js';
import { drawFitness } from './evolve.js';

const OVERLAY_ALPHA = 0.8;
const MASK_ALPHA = 140; // of 255, for the painted labels shown over the photo
const POLL_MS = 400;
const NOT_SALIENT_COLOUR = [120, 120, 120];
const CLASS_COLOURS = [[230, 40, 40], [40, 200, 60], [50, 90, 240], [240, 200, 30], [200, 60, 220],
  [30, 200, 210], [250, 130, 30], [140, 90, 40]];

/**
 * @param {HTMLElement} root the panel's body (#salience)
 * @param {{api: ReturnType<import('./api.js').createApi>, overlay: ReturnType<import('./overlay.js').createOverlay>,
 *          notice: object, getRequest: () => object|null, onResult: (painting: object) => void}} hooks
 *   `getRequest` gives the painting request of the left panel (null if its options are invalid); `onResult`
 *   shows a finished search's painting
 */
export function createSalience(root, { api, overlay, notice, getRequest, onResult }) {
  let image = null; // the uploaded image resource {id, width, height}
  let models = [];
  let overlayImg = null; // the loaded overlay picture, drawn at the photo's size
  let overlayToken = 0;
  let labels = null; // Uint8Array(width * height)
  let maskCanvas = null; // the painted labels, coloured, at the photo's size
  let brushOn = false;
  let stroke = null; // the last point of the brush stroke being drawn
  let search = null; // {id, timer, bestGeneration}
  let painterIsSalience = false;

  const ui = {
    model: el('select', { id: 'salience-model', 'aria-label': 'Salience model' }),
    overlay: el('select', { id: 'salience-overlay', 'aria-label': 'Salience overlay' }, [
      el('option', { value: 'off', textContent: 'Off' }),
      el('option', { value: 'map', textContent: 'Salience' }),
      el('option', { value: 'classes', textContent: 'Classes' }),
    ]),
    remove: el('button', { type: 'button', className: 'button button-ghost', id: 'salience-delete',
      textContent: 'Delete model', disabled: true }),
    legend: el('p', { className: 'help', id: 'salience-legend' }),
    classes: el('input', { id: 'salience-classes', type: 'text', value: 'edge, ridge, corner',
      'aria-describedby': 'salience-classes-help' }),
    brush: el('select', { id: 'salience-brush', 'aria-label': 'Brush class' }),
    size: el('input', { id: 'salience-brush-size', type: 'range', min: '1', max: '40', value: '6',
      'aria-label': 'Brush size in photo pixels' }),
    brushToggle: el('button', { type: 'button', className: 'button button-secondary', id: 'salience-brush-toggle',
      'aria-pressed': 'false', textContent: 'Mark examples' }),
    clear: el('button', { type: 'button', className: 'button button-ghost', id: 'salience-clear',
      textContent: 'Clear marks' }),
    name: el('input', { id: 'salience-name', type: 'text', placeholder: 'my-model', 'aria-label': 'Model name' }),
    train: el('button', { type: 'button', className: 'button button-secondary', id: 'salience-train',
      textContent: 'Train' }),
    generations: el('input', { id: 'salience-generations', type: 'number', min: '1', max: '500', value: '10',
      'aria-label': 'Generations' }),
    population: el('input', { id: 'salience-population', type: 'number', min: '4', max: '200', value: '12',
      'aria-label': 'Population' }),
    start: el('button', { type: 'button', className: 'button button-primary', id: 'salience-search',
      textContent: 'Search' }),
    cancel: el('button', { type: 'button', className: 'button button-ghost', id: 'salience-cancel',
      textContent: 'Cancel', disabled: true }),
    status: el('p', { className: 'hint', id: 'salience-status', 'aria-live': 'polite' }),
    plot: el('canvas', { id: 'salience-plot', className: 'evolve-plot', role: 'img',
      'aria-label': 'Best (green) and mean (blue) fitness per generation' }),
    best: el('img', { id: 'salience-best', alt: 'The best painting so far', hidden: true }),
  };
  const searchBox = el('div', { className: 'salience-search', id: 'salience-search-box', hidden: true }, [
    el('h3', { className: 'card-subtitle', textContent: 'Genetic search' }),
    el('label', { for: 'salience-generations', textContent: 'Generations ' }), ui.generations,
    el('label', { for: 'salience-population', textContent: ' Population ' }), ui.population,
    el('div', { className: 'button-row' }, [ui.start, ui.cancel]),
    ui.status, ui.plot, ui.best,
  ]);
  root.replaceChildren(
    el('label', { for: 'salience-model', textContent: 'Model ' }), ui.model, ui.remove,
    el('label', { for: 'salience-overlay', textContent: ' Overlay ' }), ui.overlay, ui.legend,
    el('h3', { className: 'card-subtitle', textContent: 'Train a model' }),
    el('label', { for: 'salience-classes', textContent: 'Classes ' }), ui.classes,
    el('p', { className: 'help', id: 'salience-classes-help',
      textContent: 'Comma-separated names. Paint examples of each and of "not salient", then train.' }),
    el('div', { className: 'button-row' }, [ui.brush, ui.size, ui.brushToggle, ui.clear]),
    el('div', { className: 'button-row' }, [ui.name, ui.train]),
    searchBox,
  );

  const classNames = () => ui.classes.value.split(',').map((s) => s.trim()).filter(Boolean);
  const colourOf = (label) => (label === 1 ? NOT_SALIENT_COLOUR : CLASS_COLOURS[(label - 2) % CLASS_COLOURS.length]);

  function fillBrushes() {
    const keep = ui.brush.value;
    ui.brush.replaceChildren(
      el('option', { value: '1', textContent: 'Not salient' }),
      ...classNames().map((name, k) => el('option', { value: String(k + 2), textContent: name })),
      el('option', { value: '0', textContent: 'Erase' }),
    );
    if ([...ui.brush.options].some((o) => o.value === keep)) ui.brush.value = keep;
  }

  function fillModels(selected) {
    ui.model.replaceChildren(...models.map((m) => el('option', {
      value: m.name, textContent: m.builtin ? `${m.name} (built in)` : m.name,
    })));
    if (selected && models.some((m) => m.name === selected)) ui.model.value = selected;
    updateRemove();
  }

  function updateRemove() {
    const chosen = models.find((m) => m.name === ui.model.value);
    ui.remove.disabled = !chosen || chosen.builtin;
    fillOverlays(chosen);
  }

  /** The overlay choices: off, the map, the classes and one probability per class of the chosen model. */
  function fillOverlays(chosen) {
    const keep = ui.overlay.value;
    const names = chosen ? chosen.classes.map((c) => c.name) : [];
    ui.overlay.replaceChildren(
      el('option', { value: 'off', textContent: 'Off' }),
      el('option', { value: 'map', textContent: 'Salience' }),
      el('option', { value: 'classes', textContent: 'Classes' }),
      ...names.map((name) => el('option', { value: `probability:${name}`, textContent: `Probability: ${name}` })),
    );
    ui.overlay.value = [...ui.overlay.options].some((o) => o.value === keep) ? keep : 'off';
  }

  /** The URL of the chosen overlay in a salience response (null if its class is gone). */
  function overlayUrl(sal, choice) {
    if (choice === 'map') return sal.map_url;
    if (choice === 'classes') return sal.classes_url;
    const name = choice.slice('probability:'.length);
    const cls = sal.classes.find((c) => c.name === name);
    return cls ? cls.probability_url : null;
  }

  async function removeModel() {
    const chosen = models.find((m) => m.name === ui.model.value);
    if (!chosen || chosen.builtin) return;
    ui.remove.disabled = true;
    try {
      await api.deleteSalienceModel(chosen.id);
      await refreshModels('default');
      notice.info(`The salience model "${chosen.name}" was deleted.`);
      if (ui.overlay.value !== 'off') showOverlay();
    } catch (err) {
      updateRemove();
      notice.error(`The model could not be deleted: ${err.message}`);
    }
  }

  async function refreshModels(selected = ui.model.value) {
    try {
      models = await api.listSalienceModels();
      fillModels(selected);
    } catch (err) {
      notice.error(`The salience models could not be loaded: ${err.message}`);
    }
  }

  // --- overlay ------------------------------------------------------------------------------------------
  async function showOverlay() {
    const token = ++overlayToken;
    overlayImg = null;
    ui.legend.textContent = '';
    overlay.redraw();
    if (!image || ui.overlay.value === 'off') return;
    ui.legend.textContent = 'Measuring the salience…';
    try {
      const choice = ui.overlay.value;
      const sal = await api.getSalience(image.id, ui.model.value || 'default');
      const source = overlayUrl(sal, choice);
      if (!source) throw new Error(`the model has no class "${choice.slice('probability:'.length)}"`);
      const { blob } = await api.fetchBlob(source);
      const url = URL.createObjectURL(blob);
      const img = await loadImage(url);
      if (token !== overlayToken) return;
      overlayImg = img;
      root.dataset.overlay = choice;
      const probable = sal.classes.find((c) => `probability:${c.name}` === choice);
      ui.legend.replaceChildren(...(choice === 'map'
        ? ['Orange: salient (opacity = salience).']
        : probable ? [el('span', { className: 'salience-class', dataset: { name: probable.name } }, [
          el('span', { className: 'swatch', style: `background: rgb(${probable.color.map((v) => Math.round(v * 255))})` }),
          ` ${probable.name}: opacity = its probability `])]
        : sal.classes.map((c) => el('span', { className: 'salience-class', dataset: { name: c.name } }, [
          el('span', { className: 'swatch', style: `background: rgb(${c.color.map((v) => Math.round(v * 255))})` }),
          ` ${c.name} `]))));
      overlay.redraw();
    } catch (err) {
      if (token === overlayToken) {
        ui.legend.textContent = '';
        notice.error(`The salience overlay could not be shown: ${err.message}`);
      }
    }
  }

  overlay.addLayer((ctx) => {
    if (!image) return;
    if (overlayImg) {
      ctx.globalAlpha = OVERLAY_ALPHA;
      ctx.drawImage(overlayImg, 0, 0, image.width, image.height);
      ctx.globalAlpha = 1;
    }
    if (maskCanvas) ctx.drawImage(maskCanvas, 0, 0);
  });

  // --- brush --------------------------------------------------------------------------------------------
  function resetMask() {
    if (!image) return;
    labels = new Uint8Array(image.width * image.height);
    maskCanvas = document.createElement('canvas');
    maskCanvas.width = image.width;
    maskCanvas.height = image.height;
    root.dataset.marked = '{}';
    overlay.redraw();
  }

  /** Paint a disc of the brush's label at (x, y) into the labels and the shown mask. */
  function dab(x, y) {
    const r = Number(ui.size.value) / 2;
    const label = Number(ui.brush.value);
    const x0 = Math.max(0, Math.floor(x - r));
    const x1 = Math.min(image.width - 1, Math.ceil(x + r));
    const y0 = Math.max(0, Math.floor(y - r));
    const y1 = Math.min(image.height - 1, Math.ceil(y + r));
    if (x1 < x0 || y1 < y0) return;
    const ctx = maskCanvas.getContext('2d');
    const patch = ctx.getImageData(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    const [cr, cg, cb] = label ? colourOf(label) : [0, 0, 0];
    for (let py = y0; py <= y1; py += 1) {
      for (let px = x0; px <= x1; px += 1) {
        if ((px + 0.5 - x) ** 2 + (py + 0.5 - y) ** 2 > r * r) continue;
        labels[py * image.width + px] = label;
        const o = ((py - y0) * patch.width + (px - x0)) * 4;
        patch.data[o] = cr;
        patch.data[o + 1] = cg;
        patch.data[o + 2] = cb;
        patch.data[o + 3] = label ? MASK_ALPHA : 0;
      }
    }
    ctx.putImageData(patch, x0, y0);
  }

  function line(from, to) {
    const steps = Math.max(1, Math.ceil(Math.hypot(to.x - from.x, to.y - from.y) / Math.max(1, Number(ui.size.value) / 3)));
    for (let i = 1; i <= steps; i += 1) dab(from.x + ((to.x - from.x) * i) / steps, from.y + ((to.y - from.y) * i) / steps);
    overlay.redraw();
  }

  overlay.addPointerHandler({
    active: () => brushOn,
    cursor: () => (brushOn ? 'crosshair' : ''),
    down(point) {
      if (!brushOn || !labels) return false;
      stroke = point;
      dab(point.x, point.y);
      overlay.redraw();
      return true;
    },
    move(point) {
      if (!stroke) return;
      line(stroke, point);
      stroke = point;
    },
    up() {
      stroke = null;
      const counts = {};
      for (const v of labels) if (v) counts[v] = (counts[v] ?? 0) + 1;
      root.dataset.marked = JSON.stringify(counts); // labelled pixels per label
    },
  });

  function maskDataUrl() {
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const ctx = canvas.getContext('2d');
    const data = ctx.createImageData(image.width, image.height);
    for (let i = 0; i < labels.length; i += 1) {
      data.data[4 * i] = labels[i];
      data.data[4 * i + 3] = labels[i] ? 255 : 0;
    }
    ctx.putImageData(data, 0, 0);
    return canvas.toDataURL('image/png');
  }

  async function train() {
    if (!image || !labels) return;
    const name = ui.name.value.trim();
    if (!name) {
      notice.error('Give the model a name first.');
      ui.name.focus();
      return;
    }
    ui.train.disabled = true;
    try {
      const model = await api.createSalienceModel({
        name, classes: classNames(), examples: [{ image_id: image.id, mask: maskDataUrl() }],
      });
      await refreshModels(model.name);
      notice.success(`The salience model "${model.name}" is trained; paintings and overlays now use it.`);
      if (ui.overlay.value !== 'off') showOverlay();
    } catch (err) {
      notice.error(`The model could not be trained: ${err.message}`);
    } finally {
      ui.train.disabled = false;
    }
  }

  // --- the genetic search -------------------------------------------------------------------------------
  function showProgress(painting) {
    const s = painting.salience ?? {};
    const history = s.fitness_history ?? [];
    drawFitness(ui.plot, history);
    root.dataset.generations = String(history.length);
    const last = history[history.length - 1];
    ui.status.textContent = last
      ? `Generation ${last.generation} of ${s.generations}: best ${last.best.toFixed(4)}, mean ${last.mean.toFixed(4)}`
        + (painting.status === 'running' || painting.status === 'queued' ? '' : ` · ${painting.status}`)
      : `${painting.status === 'queued' ? 'Queued' : 'Analysing the photo'}…`;
    if (last && search && last.generation !== search.bestGeneration && s.best_url) {
      search.bestGeneration = last.generation;
      api.fetchBlob(s.best_url).then(({ blob }) => {
        if (ui.best.src) URL.revokeObjectURL(ui.best.src);
        ui.best.src = URL.createObjectURL(blob);
        ui.best.hidden = false;
      }).catch(() => {});
    }
  }

  function stopPolling() {
    if (search?.timer) window.clearTimeout(search.timer);
    search = null;
    ui.start.disabled = !image;
    ui.cancel.disabled = true;
  }

  async function poll() {
    if (!search) return;
    try {
      const painting = await api.getSalienceSearch(search.id);
      showProgress(painting);
      if (['done', 'failed', 'cancelled'].includes(painting.status)) {
        stopPolling();
        root.dataset.searchStatus = painting.status;
        if (painting.status === 'done') onResult(painting);
        else if (painting.status === 'failed') notice.error(`The search failed: ${painting.error?.message ?? ''}`);
        return;
      }
    } catch (err) {
      notice.error(`The search's progress could not be read: ${err.message}`);
    }
    if (search) search.timer = window.setTimeout(poll, POLL_MS);
  }

  async function startSearch() {
    if (!image || search) return;
    const base = getRequest();
    if (!base) return;
    const body = { ...base, generations: Number(ui.generations.value), population: Number(ui.population.value),
      salience_model: ui.model.value || 'default' };
    delete body.painter;
    ui.start.disabled = true;
    try {
      const painting = await api.createSalienceSearch(body);
      search = { id: painting.id, timer: 0, bestGeneration: null };
      root.dataset.searchStatus = painting.status;
      ui.cancel.disabled = false;
      ui.best.hidden = true;
      showProgress(painting);
      poll();
    } catch (err) {
      ui.start.disabled = false;
      notice.error(`The search could not be started: ${err.message}`);
      if (err.field === 'generations') ui.generations.focus();
      else if (err.field === 'population') ui.population.focus();
    }
  }

  async function cancelSearch() {
    if (!search) return;
    ui.cancel.disabled = true;
    try {
      await api.deletePainting(search.id);
    } catch (err) {
      ui.cancel.disabled = false;
      notice.error(`The search could not be cancelled: ${err.message}`);
    }
  }

  listen(ui.overlay, 'change', showOverlay);
  listen(ui.model, 'change', () => {
    updateRemove(); // may turn a probability overlay of a class the new model lacks off
    showOverlay();
  });
  listen(ui.remove, 'click', removeModel);
  listen(ui.classes, 'input', fillBrushes);
  listen(ui.brushToggle, 'click', () => {
    brushOn = !brushOn && !!image;
    ui.brushToggle.setAttribute('aria-pressed', String(brushOn));
  });
  listen(ui.clear, 'click', resetMask);
  listen(ui.train, 'click', train);
  listen(ui.start, 'click', startSearch);
  listen(ui.cancel, 'click', cancelSearch);
  fillBrushes();
  drawFitness(ui.plot, []);
  ui.start.disabled = true;
  refreshModels('default');

  return {
    /** A new photo: marks and overlay start afresh. */
    setImage(next) {
      image = next;
      resetMask();
      ui.start.disabled = !image || !!search;
      showOverlay();
    },
    /** The chosen painter (its description): the search shows for the salience painter. */
    setPainter(painter) {
      painterIsSalience = painter?.name === 'salience';
      searchBox.hidden = !painterIsSalience;
    },
    /** The model a salience painting names. */
    model: () => ui.model.value || 'default',
  };
}
