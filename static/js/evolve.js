/**
 * The Evolve view (issue 6): rate paintings instead of moving sliders.
 *
 * POST /api/v1/evolutions starts an interactive genetic search on the current photo, over the parameters of a
 * painter of the registry, or of one of its presets (the space picker lists them); the nine candidates of a
 * generation render on the workers, and this view polls the evolution and shows each candidate as soon as
 * it is done (the grid fills progressively). Under each candidate a graduated red-amber-green bar takes the
 * rating: a click at a position sets the score in [-1, 1] and sends it; with the keyboard, 1-9 picks a
 * candidate (or focus its bar), the arrow keys move the score (Home/End for -1/+1) and Enter rates. The
 * answer is the next generation. With "Rate several before going on" (off by default) clicks only mark
 * scores, and "Next generation" sends them all as one step. Hovering a candidate zooms into it about the
 * pointer. "Undo" reverts the last step; "Use this one" paints that candidate at full size through the
 * paintings machinery (handed to `onFinish`, which follows the job with the editor's own job and result
 * views). A small canvas plots the mean and best fitness per generation (like seed 000 Fig. 10), and a
 * strip lists the candidates rated so far. The session's id is kept in localStorage, so a reload resumes
 * it (`resume`, with the `restoreImage` hook putting its photo back).
 */

import { ApiError } from './api.js';
import { el } from './dom.js';
import { listen } from './events.js';

export const POLL_MS = 200;
const KEY_STEP = 0.1;
/** localStorage key of the session a reload resumes. */
export const STORAGE_KEY = 'painterly.evolution';
const ZOOM = 'is-zoomed';

/** Colour of a score on the bar's gradient (red -1, amber 0, green +1). */
export function scoreColor(score) {
  const t = (Math.min(1, Math.max(-1, score)) + 1) / 2;
  const mix = (a, b, u) => Math.round(a + (b - a) * u);
  const [from, to, u] = t < 0.5 ? [[211, 47, 47], [245, 158, 11], t * 2] : [[245, 158, 11], [22, 163, 74], t * 2 - 1];
  return `rgb(${mix(from[0], to[0], u)}, ${mix(from[1], to[1], u)}, ${mix(from[2], to[2], u)})`;
}

function storage() {
  try { return window.localStorage; } catch { return null; }
}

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
export function createEvolve(view, api, { getImage, notice, onFinish, restoreImage }) {
  let evolution = null;
  let busy = false;
  let pollToken = 0;
  let picked = null;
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

  const multi = () => Boolean(view.multi?.checked);
  const marked = () => cells.filter((c) => c.rated);

  function updateControls() {
    const image = getImage();
    view.start.disabled = busy || !image;
    view.undo.disabled = busy || !evolution || !evolution.ratings.length;
    view.best.disabled = busy || !evolution;
    if (view.next) {
      view.next.hidden = !multi();
      view.next.disabled = busy || !evolution || !marked().length;
      view.next.textContent = marked().length ? `Next generation (${marked().length} rated)` : 'Next generation';
    }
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
      const number = el('span', { className: 'evolve-number', 'aria-hidden': 'true' }, [String(i + 1)]);
      const marker = el('span', { className: 'evolve-marker', 'aria-hidden': 'true' });
      const bar = el('div', {
        className: 'evolve-bar', role: 'slider', tabindex: '0', 'aria-valuemin': '-1', 'aria-valuemax': '1',
        'aria-valuenow': '0', 'aria-valuetext': '0, neutral', 'aria-label': `Rate candidate ${i + 1}`,
        title: 'Click: red = bad, amber = neutral, green = excellent. Keys: arrows then Enter.',
        dataset: { index: String(i) },
      }, [marker]);
      const use = el('button', { type: 'button', className: 'button button-ghost evolve-use' },
        ['Use this one']);
      const frame = el('div', { className: 'evolve-frame' }, [img]);
      const figure = el('figure', { className: 'evolve-cell', dataset: { index: String(i), status: 'queued' } },
        [number, frame, bar, use]);
      const cell = { figure, frame, img, bar, marker, use, candidate: null, pending: 0, rated: false };
      listen(bar, 'click', (event) => {
        const rect = bar.getBoundingClientRect();
        pick(cell, { focus: false });
        rate(cell, scoreAt(event.clientX - rect.left, rect.width));
      });
      listen(bar, 'keydown', (event) => onKey(cell, event));
      listen(bar, 'focus', () => pick(cell, { focus: false }));
      listen(use, 'click', () => finish(cell.candidate));
      listen(frame, 'pointermove', (event) => {
        if (!img.getAttribute('src')) return;
        const rect = frame.getBoundingClientRect();
        const x = ((event.clientX - rect.left) / rect.width) * 100;
        const y = ((event.clientY - rect.top) / rect.height) * 100;
        img.style.transformOrigin = `${x.toFixed(1)}% ${y.toFixed(1)}%`;
        frame.classList.add(ZOOM);
      });
      listen(frame, 'pointerleave', () => frame.classList.remove(ZOOM));
      cells.push(cell);
      view.grid.append(figure);
    }
  }

  function pick(cell, { focus = true } = {}) {
    if (picked && picked !== cell) picked.figure.classList.remove('is-picked');
    picked = cell;
    cell.figure.classList.add('is-picked');
    if (focus) cell.bar.focus();
  }

  /** 1-9 pick a candidate from anywhere in the view (not while typing in a field). */
  function onViewKey(event) {
    if (view.root.hidden || event.ctrlKey || event.metaKey || event.altKey) return;
    const target = event.target;
    if (target instanceof HTMLElement && target.matches('input, select, textarea')) return;
    if (/^[1-9]$/.test(event.key) && cells[Number(event.key) - 1]) {
      pick(cells[Number(event.key) - 1]);
      event.preventDefault();
    } else if (picked && target === document.body && (event.key.startsWith('Arrow') || event.key === 'Enter')) {
      onKey(picked, event);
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
        cell.frame.classList.remove(ZOOM);
        cell.marker.hidden = true;
        cell.pending = 0;
        cell.rated = false;
        cell.figure.classList.remove('is-rated');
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
    else if (multi()) text = 'Mark as many candidates as you like on their bars, then press “Next generation”.';
    else text = 'Rate the candidate you feel most strongly about: click its bar (red bad, green excellent).';
    if (evolution.converged) {
      text += ' The ratings have settled: “Paint the best” paints the favourite so far, or keep rating to explore.';
    }
    view.status.textContent = text;
    drawFitness(view.plot, evolution.fitness_history);
    renderHistory();
    updateControls();
  }

  /** The strip of rated candidates, latest first, each framed in its score's colour. */
  function renderHistory() {
    if (!view.history) return;
    const items = (evolution?.ratings ?? []).map((r, i) => ({ ...r, n: i + 1 })).reverse();
    view.history.replaceChildren(...items.map((r) => {
      const label = `Rating ${r.n}: ${r.score.toFixed(2)}, ${describeScore(r.score)} (generation ${r.generation})`;
      const picture = r.image_url
        ? el('img', { src: r.image_url, alt: label, loading: 'lazy' })
        : el('div', { className: 'evolve-literal', role: 'img', 'aria-label': label }, ['typed settings']);
      picture.style.setProperty('--score', scoreColor(r.score));
      return el('li', { title: label, dataset: { score: String(r.score) } },
        [picture, el('span', {}, [r.score.toFixed(2)])]);
    }));
  }

  function remember() {
    const store = storage();
    if (!store || !evolution) return;
    try {
      store.setItem(STORAGE_KEY, JSON.stringify({ id: evolution.id, image_id: evolution.image_id }));
    } catch { /* private mode: no resume */ }
  }

  async function follow(current) {
    evolution = current;
    remember();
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
    if (view.model && view.model.value !== 'gp') body.search = { model: view.model.value };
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
    if (multi()) {                       // only marked; "Next generation" sends them together
      cell.rated = true;
      cell.figure.classList.add('is-rated');
      cell.figure.style.setProperty('--rated', scoreColor(cell.pending));
      updateControls();
      return;
    }
    act(() => request('POST', `/evolutions/${encodeURIComponent(evolution.id)}/ratings`,
      { candidate_id: cell.candidate.id, score: cell.pending }), 'The rating was not accepted');
  }

  function next() {
    const rated = marked();
    if (!evolution || !rated.length || busy) return;
    const ratings = rated.map((c) => ({ candidate_id: c.candidate.id, score: c.pending }));
    act(() => request('POST', `/evolutions/${encodeURIComponent(evolution.id)}/ratings`, { ratings }),
      'The ratings were not accepted');
  }

  /** Resume the session kept in localStorage (after a reload); false if there is none to resume. */
  async function resume() {
    const store = storage();
    let saved = null;
    try { saved = JSON.parse(store?.getItem(STORAGE_KEY) ?? 'null'); } catch { saved = null; }
    if (!saved?.id) return false;
    let current;
    try {
      current = await request('GET', `/evolutions/${encodeURIComponent(saved.id)}`);
    } catch {
      store?.removeItem(STORAGE_KEY);
      return false;
    }
    if (restoreImage && getImage()?.id !== current.image_id) {
      try { await restoreImage(current.image_id); } catch { return false; }
    }
    buildGrid();
    follow(current);
    notice.info(`Resumed your evolution at generation ${current.generation}.`);
    return true;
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
  if (view.next) listen(view.next, 'click', next);
  if (view.multi) {
    listen(view.multi, 'change', () => {
      for (const cell of cells) {
        cell.rated = false;
        cell.figure.classList.remove('is-rated');
      }
      if (evolution) render(); else updateControls();
    });
  }
  listen(document, 'keydown', onViewKey);
  drawFitness(view.plot, []);
  updateControls();

  return {
    /** Call when the photo changes: a new photo needs a new evolution. */
    photoChanged() {
      pollToken += 1;
      evolution = null;
      renderHistory();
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
    resume,
    get evolution() { return evolution; },
  };
}
