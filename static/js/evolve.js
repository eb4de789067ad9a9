/**
 * The Evolve view (issue 6): rate paintings instead of moving sliders.
 *
 * POST /api/v1/evolutions starts an interactive genetic search on the current photo, over the parameters of a
 * painter of the registry, or of one of its presets (the space picker lists them); the nine candidates of a
 * generation render on the workers, and this view polls the evolution until they are done. Under each
 * candidate a graduated red-amber-green bar takes the rating: a click at a position sets the score in [-1, 1]
 * and sends it; with the keyboard, focus the bar, move the score with the arrow keys (Home/End for -1/+1)
 * and press Enter. The answer is the next generation. "Undo" reverts the last rating; "Use this one" paints
 * that candidate at full size through the paintings machinery (handed to `onFinish`, which follows the job
 * with the editor's own job and result views). A small canvas plots the mean and best fitness per
 * generation (like seed 000 Fig. 10).
 */

import { ApiError } from './api.js';
import { el } from './dom.js';
import { listen } from './events.js';

export const POLL_MS = 250;
const KEY_STEP = 0.1;

/** Score of a click at `x` pixels on a bar `width` pixels wide: -1 at the left end, +1 at the right. */
export function scoreAt(x, width) {
  if (!(width > 0)) return 0;
  const score = (2 * x) / width - 1;
  return Math.round(Math.min(1, Math.max(-1, score)) * 100) / 100;
}

/** A readable name of a score, for screen readers and the hint. */
export function describeScore(score) {
  if (score <= -0.6) return 'bad';
  if (score < -0.2) return 'poor';
  if (score <= 0.2) return 'neutral';
  if (score < 0.6) return 'good';
  return 'excellent';
}

function sleep(ms) {
  return new Promise((resolve) => { window.setTimeout(resolve, ms); });
}

/**
 * Draw the mean and best fitness per generation.
 *
 * @param {HTMLCanvasElement} canvas
 * @param {{generation: number, mean: number, best: number}[]} history
 */
export function drawFitness(canvas, history) {
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.clientWidth || 240;
  const height = canvas.clientHeight || 110;
  canvas.width = Math.round(width * ratio);
  canvas.height = Math.round(height * ratio);
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, width, height);
  const pad = { left: 30, right: 8, top: 8, bottom: 18 };
  const w = width - pad.left - pad.right;
  const h = height - pad.top - pad.bottom;
  const values = history.flatMap((p) => [p.mean, p.best]);
  const lo = Math.min(0.45, ...values);
  const hi = Math.max(0.55, ...values);
  const n = Math.max(1, history.length - 1);
  const x = (i) => pad.left + (w * i) / n;
  const y = (v) => pad.top + h * (1 - (v - lo) / (hi - lo));
  ctx.strokeStyle = '#c9cede';
  ctx.lineWidth = 1;
  ctx.strokeRect(pad.left, pad.top, w, h);
  ctx.fillStyle = '#6b7280';
  ctx.font = '10px system-ui, sans-serif';
  ctx.textAlign = 'right';
  ctx.fillText(hi.toFixed(2), pad.left - 3, pad.top + 8);
  ctx.fillText(lo.toFixed(2), pad.left - 3, pad.top + h);
  ctx.textAlign = 'center';
  ctx.fillText(`generation ${Math.max(0, history.length - 1)}`, pad.left + w / 2, height - 4);
  for (const [key, color] of [['mean', '#3d5afe'], ['best', '#16a34a']]) {
    ctx.strokeStyle = color;
    ctx.fillStyle = color;
    ctx.lineWidth = 2;
    ctx.beginPath();
    history.forEach((p, i) => (i ? ctx.lineTo(x(i), y(p[key])) : ctx.moveTo(x(i), y(p[key]))));
    ctx.stroke();
    if (history.length === 1) ctx.fillRect(x(0) - 2, y(history[0][key]) - 2, 4, 4);
  }
}

/**
 * Build the Evolve view.
 *
 * @param {Record<string, HTMLElement>} view the elements of the view (see editor.html, ids "evolve-*")
 * @param {ReturnType<import('./api.js').createApi>} api
 * @param {{getImage: () => object|null, notice: object, onFinish: (request: () => Promise<object>) => void}} hooks
 *   `onFinish` gets a function that starts the full-size painting (POST .../finish) and returns the job
 */
export function createEvolve(view, api, { getImage, notice, onFinish }) {
  let evolution = null;
  let busy = false;
  let pollToken = 0;
  const cells = [];
  // The request fields of each space offered, by the value of its option: {painter, preset?} from the
  // registry, or {space} for a server without it (whose spaces are "segmentation" and the layered presets).
  const spaces = new Map([...view.space.options].map((o) => [o.value, { space: o.value }]));

  function request(method, path, json) {
    return api.request(method, path, json === undefined ? {} : { json }).then((r) => r.body);
  }

  function setBusy(value) {
    busy = value;
    view.root.classList.toggle('is-busy', value);
    view.root.setAttribute('aria-busy', value ? 'true' : 'false');
    updateControls();
  }

  function updateControls() {
    const image = getImage();
    view.start.disabled = busy || !image;
    view.undo.disabled = busy || !evolution || !evolution.ratings.length;
    view.best.disabled = busy || !evolution;
    for (const cell of cells) {
      const ready = cell.candidate?.status === 'done';
      cell.use.disabled = busy || !ready;
      cell.bar.setAttribute('aria-disabled', busy || !ready ? 'true' : 'false');
    }
    if (!image) view.status.textContent = 'Choose a photo first, then start evolving.';
  }

  function buildGrid() {
    view.grid.textContent = '';
    cells.length = 0;
    for (let i = 0; i < 9; i += 1) {
      const img = el('img', { className: 'evolve-image', alt: `Candidate ${i + 1}`, decoding: 'async' });
      const marker = el('span', { className: 'evolve-marker', 'aria-hidden': 'true' });
      const bar = el('div', {
        className: 'evolve-bar', role: 'slider', tabindex: '0', 'aria-valuemin': '-1', 'aria-valuemax': '1',
        'aria-valuenow': '0', 'aria-valuetext': '0, neutral', 'aria-label': `Rate candidate ${i + 1}`,
        title: 'Click: red = bad, amber = neutral, green = excellent. Keys: arrows then Enter.',
        dataset: { index: String(i) },
      }, [marker]);
      const use = el('button', { type: 'button', className: 'button button-ghost evolve-use' },
        ['Use this one']);
      const figure = el('figure', { className: 'evolve-cell', dataset: { index: String(i), status: 'queued' } },
        [el('div', { className: 'evolve-frame' }, [img]), bar, use]);
      const cell = { figure, img, bar, marker, use, candidate: null, pending: 0 };
      listen(bar, 'click', (event) => {
        const rect = bar.getBoundingClientRect();
        rate(cell, scoreAt(event.clientX - rect.left, rect.width));
      });
      listen(bar, 'keydown', (event) => onKey(cell, event));
      listen(use, 'click', () => finish(cell.candidate));
      cells.push(cell);
      view.grid.append(figure);
    }
  }

  function setPending(cell, score) {
    cell.pending = Math.min(1, Math.max(-1, Math.round(score * 100) / 100));
    cell.marker.style.left = `${((cell.pending + 1) / 2) * 100}%`;
    cell.marker.hidden = false;
    cell.bar.setAttribute('aria-valuenow', String(cell.pending));
    cell.bar.setAttribute('aria-valuetext', `${cell.pending}, ${describeScore(cell.pending)}`);
  }

  function onKey(cell, event) {
    const moves = { ArrowLeft: -KEY_STEP, ArrowDown: -KEY_STEP, ArrowRight: KEY_STEP, ArrowUp: KEY_STEP };
    if (event.key in moves) setPending(cell, cell.pending + moves[event.key]);
    else if (event.key === 'Home') setPending(cell, -1);
    else if (event.key === 'End') setPending(cell, 1);
    else if (event.key === 'Enter' || event.key === ' ') rate(cell, cell.pending);
    else return;
    event.preventDefault();
  }

  function render() {
    if (!evolution) return;
    view.generation.textContent = String(evolution.generation);
    view.ratings.textContent = String(evolution.ratings.length);
    view.root.dataset.generation = String(evolution.generation);
    view.root.dataset.status = evolution.status;
    evolution.candidates.forEach((candidate, i) => {
      const cell = cells[i];
      if (!cell) return;
      const changed = cell.candidate?.id !== candidate.id;
      cell.candidate = candidate;
      cell.figure.dataset.status = candidate.status;
      cell.figure.dataset.candidateId = candidate.id;
      if (changed) {
        cell.img.removeAttribute('src');
        cell.marker.hidden = true;
        cell.pending = 0;
        cell.bar.setAttribute('aria-valuenow', '0');
      }
      if (candidate.status === 'done' && cell.img.getAttribute('src') !== candidate.image_url) {
        cell.img.src = candidate.image_url;
      }
      cell.img.alt = `Candidate ${i + 1} of generation ${candidate.generation}`
        + (candidate.status === 'done' ? '' : ` (${candidate.status})`);
    });
    const done = evolution.candidates.filter((c) => c.status === 'done').length;
    let text;
    if (evolution.status === 'failed') text = 'Some candidates could not be painted.';
    else if (evolution.status === 'rendering') text = `Painting the candidates… ${done} of 9 ready.`;
    else text = 'Rate the candidate you feel most strongly about: click its bar (red bad, green excellent).';
    if (evolution.converged) text += ' The search has stopped improving: pick the one you like.';
    view.status.textContent = text;
    drawFitness(view.plot, evolution.fitness_history);
    updateControls();
  }

  async function follow(current) {
    evolution = current;
    const token = ++pollToken;
    render();
    while (token === pollToken && evolution.status === 'rendering') {
      await sleep(POLL_MS);
      if (token !== pollToken) return;
      try {
        evolution = await request('GET', `/evolutions/${encodeURIComponent(evolution.id)}`);
      } catch (err) {
        if (err instanceof ApiError && (err.status === 0 || err.status === 503)) continue;
        notice.error(`The evolution could not be updated: ${err.message}`);
        return;
      }
      render();
    }
  }

  async function act(work, failure) {
    if (busy) return;
    setBusy(true);
    try {
      const next = await work();
      setBusy(false);
      follow(next);
    } catch (err) {
      setBusy(false);
      if (err instanceof ApiError && err.status === 409 && evolution) {
        notice.info(`${err.message} The view shows the current generation again.`);
        follow(await request('GET', `/evolutions/${encodeURIComponent(evolution.id)}`));
      } else {
        notice.error(`${failure}: ${err.message}`);
      }
    }
  }

  function start() {
    const image = getImage();
    if (!image) return;
    const body = { image_id: image.id, ...(spaces.get(view.space.value) ?? { space: view.space.value }) };
    const seed = view.seed.value.trim();
    if (seed !== '') body.seed = Number(seed);
    buildGrid();
    act(async () => {
      const created = await request('POST', '/evolutions', body);
      notice.info('Evolution started: rate one candidate per generation.');
      return created;
    }, 'The evolution could not be started');
  }

  function rate(cell, score) {
    if (!evolution || !cell.candidate || cell.candidate.status !== 'done' || busy) return;
    setPending(cell, score);
    act(() => request('POST', `/evolutions/${encodeURIComponent(evolution.id)}/ratings`,
      { candidate_id: cell.candidate.id, score: cell.pending }), 'The rating was not accepted');
  }

  function undo() {
    if (!evolution) return;
    act(() => request('POST', `/evolutions/${encodeURIComponent(evolution.id)}/undo`),
      'The last rating could not be undone');
  }

  function finish(candidate) {
    if (!evolution || busy) return;
    const id = evolution.id;
    const body = candidate ? { candidate_id: candidate.id } : {};
    const maxSize = Number(view.maxSize?.value);
    if (Number.isInteger(maxSize) && maxSize >= 16 && maxSize <= 4096) body.max_size = maxSize;
    onFinish(() => request('POST', `/evolutions/${encodeURIComponent(id)}/finish`, body));
  }

  buildGrid();
  listen(view.start, 'click', start);
  listen(view.undo, 'click', undo);
  listen(view.best, 'click', () => finish(null));
  drawFitness(view.plot, []);
  updateControls();

  return {
    /** Call when the photo changes: a new photo needs a new evolution. */
    photoChanged() {
      pollToken += 1;
      evolution = null;
      buildGrid();
      view.generation.textContent = '0';
      view.ratings.textContent = '0';
      delete view.root.dataset.generation;
      drawFitness(view.plot, []);
      updateControls();
      if (getImage()) view.status.textContent = 'Pick what to evolve and press Start.';
    },
    /**
     * Offer the painters as spaces, each followed by its presets ("Layered strokes · Van Gogh"); the one
     * named by the picker's `data-default` is chosen. A server without the registry (`registry` false)
     * keeps its "segmentation" space and gets the presets besides it.
     *
     * @param {object[]} painters the registry (painters.js)
     * @param {{registry: boolean}} options
     */
    setSpaces(painters, { registry }) {
      const wanted = view.space.dataset.default ?? view.space.value;
      if (registry) {
        spaces.clear();
        view.space.replaceChildren();
      }
      const add = (body, label) => {
        const value = body.space ?? (body.preset === undefined ? body.painter : `${body.painter}/${body.preset}`);
        if (spaces.has(value)) return;
        spaces.set(value, body);
        view.space.append(el('option', { value }, [label]));
      };
      for (const painter of painters) {
        const count = painter.parameters.length;
        if (registry) add({ painter: painter.name }, `${painter.label} (${count} ${count === 1 ? 'parameter' : 'parameters'})`);
        for (const preset of painter.presets) {
          add(registry ? { painter: painter.name, preset: preset.name } : { space: preset.name },
            `${painter.label} · ${preset.label}`);
        }
      }
      if (spaces.has(wanted)) view.space.value = wanted;
    },
    redraw() {
      drawFitness(view.plot, evolution?.fitness_history ?? []);
    },
    get evolution() { return evolution; },
  };
}
