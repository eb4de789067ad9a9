/**
 * Projects: the photo being painted and everything the studio holds about it, saved on the server as the
 * person edits (PATCH /api/v1/projects/{id}, debounced), with its own URL (/p/{id}), restored on reload,
 * renamed, duplicated, deleted, exported and imported as one JSON file. The start page (no project open)
 * lists "Your projects". Global undo / redo (undo.js) of the edits lives here too: Ctrl+Z, Ctrl+Shift+Z
 * (or Ctrl+Y) and the two buttons.
 *
 * What a project holds is main.js's to say: `capture()` returns the document (painter, preset, changed
 * parameters, options, regions, elements, maps) and `apply(document)` puts one back. This module never
 * looks inside the panels; it notices edits by listening to the page's input events (and checking now and
 * then, for answers that arrive later), compares the captured document with the last one, and saves it.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';
import { createUndo } from './undo.js';

export const SAVE_DEBOUNCE_MS = 700;
const CHECK_AFTER_INPUT_MS = 250;
const CHECK_EVERY_MS = 1500;
const PROJECT_PATH = /^\/p\/([0-9a-f]{32})\/?$/;
const EDIT_EVENTS = ['input', 'change', 'click', 'pointerup', 'keyup'];

/** The id of the project in the page's URL, or null on the start page. */
export function projectIdFromPath(pathname) {
  return PROJECT_PATH.exec(pathname)?.[1] ?? null;
}

/** A name for the project of an uploaded file: its name without the extension. */
export function nameFromFile(fileName) {
  const stem = String(fileName ?? '').replace(/\.[A-Za-z0-9]{1,5}$/, '').trim();
  return (stem || 'Untitled').slice(0, 200);
}

function formatDate(iso) {
  const date = new Date(iso);
  return Number.isNaN(date.getTime()) ? '' : date.toLocaleString(undefined, { dateStyle: 'medium', timeStyle: 'short' });
}

/** Whether a key press belongs to a text field (its own undo), not to the studio's. */
function inTextField(target) {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable || target.tagName === 'TEXTAREA') return true;
  return target.tagName === 'INPUT' && !['checkbox', 'radio', 'range', 'button', 'submit', 'file'].includes(target.type);
}

/**
 * @param {object} ui {bar, name, status, undo, redo, duplicate, exportLink, remove, importInput, list,
 *   listSection, listEmpty}
 * @param {ReturnType<import('./api.js').createApi>} api
 * @param {{capture: () => object, apply: (doc: object) => Promise<void>, undoKey?: (doc: object) => string,
 *          openPhoto: (imageId: string, name: string) => Promise<void>,
 *          resumePainting: (paintingId: string) => void, showPainting: (paintingId: string) => Promise<void>,
 *          notice: ReturnType<import('./notice.js').createNotice>, ready: () => boolean}} hooks
 *   `ready()` is false until the painters are loaded (a document cannot be applied before); `undoKey` says
 *   which documents are one undo step (default: equal JSON)
 */
export function createProjects(ui, api, hooks) {
  const { notice } = hooks;
  let project = null; // the project resource (without the latest edits)
  let savedKey = null; // JSON of the document as last saved
  let saveTimer = 0;
  let checkTimer = 0;
  let saving = Promise.resolve();
  let restoring = false;
  let paintings = []; // [{id}] made in this project, latest last
  let jobId = null;

  const undo = createUndo({
    capture: hooks.capture,
    key: hooks.undoKey,
    apply: async (doc) => {
      restoring = true;
      try {
        await hooks.apply(doc);
      } finally {
        restoring = false;
      }
      scheduleSave();
    },
    onChange: ({ undo: canUndo, redo: canRedo }) => {
      ui.undo.disabled = !canUndo;
      ui.redo.disabled = !canRedo;
    },
  });

  function setStatus(text, kind = '') {
    ui.status.textContent = text;
    ui.status.dataset.state = kind;
  }

  function documentNow() {
    return { ...hooks.capture(), paintings: paintings.map((p) => ({ ...p })) };
  }

  /** Send the document if it changed since the last save (one save at a time, the latest wins). */
  function save({ force = false } = {}) {
    window.clearTimeout(saveTimer);
    if (!project) return saving;
    saving = saving.then(async () => {
      const doc = documentNow();
      const key = JSON.stringify([doc, jobId]);
      if (!force && key === savedKey) return;
      setStatus('Saving…', 'saving');
      try {
        const answer = (await api.request('PATCH', `/projects/${project.id}`, { json: { document: doc, job_id: jobId } })).body;
        project = answer;
        savedKey = key;
        setStatus(`Saved ${new Date().toLocaleTimeString()}`, 'saved');
        ui.bar.dataset.revision = String(answer.revision);
      } catch (err) {
        setStatus('Not saved', 'error');
        notice.error(`The project could not be saved: ${err.message}`);
      }
    });
    return saving;
  }

  function scheduleSave() {
    window.clearTimeout(saveTimer);
    saveTimer = window.setTimeout(() => save(), SAVE_DEBOUNCE_MS);
  }

  /** An edit may have happened: record it for undo and save it. */
  function check() {
    window.clearTimeout(checkTimer);
    if (restoring || undo.busy() || !hooks.ready()) return;
    undo.record();
    if (project && JSON.stringify([documentNow(), jobId]) !== savedKey) scheduleSave();
  }

  function scheduleCheck() {
    window.clearTimeout(checkTimer);
    checkTimer = window.setTimeout(check, CHECK_AFTER_INPUT_MS);
  }

  function showProject(resource) {
    project = resource;
    ui.bar.hidden = false;
    ui.bar.dataset.project = resource.id;
    ui.name.value = resource.name;
    ui.exportLink.href = resource.export_url;
    ui.listSection.hidden = true;
    document.title = `${resource.name} · Painterly studio`;
  }

  /** Take `resource` as the open project, its document as the one saved. */
  function adopt(resource) {
    showProject(resource);
    // Imported records (another server's paintings) are kept as they are.
    paintings = (resource.document?.paintings ?? []).filter((p) => p && typeof p === 'object');
    jobId = resource.job_id ?? null;
    savedKey = JSON.stringify([documentNow(), jobId]);
  }

  // --- the start page ---------------------------------------------------------------------------------

  async function showList() {
    ui.listSection.hidden = false;
    let listed = [];
    try {
      listed = (await api.request('GET', '/projects')).body.projects;
    } catch (err) {
      notice.error(`Your projects could not be listed: ${err.message}`);
    }
    ui.list.replaceChildren(...listed.map((p) => el('li', { className: 'project-item', dataset: { project: p.id } }, [
      el('a', { className: 'project-link', href: p.studio_url }, [
        el('img', { className: 'project-thumb', src: p.thumbnail_url, alt: '', width: 96, height: 72, loading: 'lazy' }),
        el('span', { className: 'project-name', textContent: p.name }),
        el('span', { className: 'project-date', textContent: formatDate(p.updated_at) }),
      ]),
    ])));
    ui.listEmpty.hidden = listed.length > 0;
  }

  // --- opening a project ------------------------------------------------------------------------------

  async function open(id) {
    let resource;
    try {
      resource = (await api.request('GET', `/projects/${id}`)).body;
    } catch (err) {
      notice.error(err.status === 404 ? 'This project does not exist (or belongs to someone else).'
        : `The project could not be opened: ${err.message}`);
      window.history.replaceState(null, '', '/');
      await showList();
      return false;
    }
    restoring = true;
    try {
      showProject(resource);
      await hooks.openPhoto(resource.image_id, resource.name);
      await hooks.apply(resource.document ?? {});
    } catch (err) {
      notice.error(`The project could not be restored completely: ${err.message}`);
    } finally {
      restoring = false;
    }
    adopt(resource);
    undo.reset();
    const running = resource.job_id && resource.paintings.find((p) => p.id === resource.job_id);
    const done = [...resource.paintings].reverse().find((p) => p.status === 'done');
    if (running && ['queued', 'running'].includes(running.status)) {
      hooks.resumePainting(running.id);
    } else if (done) {
      await hooks.showPainting(done.id).catch(() => {});
    }
    ui.bar.dataset.restored = 'true';
    return true;
  }

  // --- what main.js tells ------------------------------------------------------------------------------

  /** A new photo was uploaded: it starts a new project (the URL becomes its own). */
  async function photoUploaded(image, fileName) {
    // The photo on the stage is no longer the open project's: nothing more is saved into that one.
    project = null;
    window.clearTimeout(saveTimer);
    ui.bar.hidden = true;
    await saving;
    try {
      const resource = (await api.request('POST', '/projects', {
        json: { image_id: image.id, name: nameFromFile(fileName), document: hooks.capture() },
      })).body;
      adopt(resource);
      window.history.pushState(null, '', resource.studio_url);
      undo.reset();
      setStatus('Saved', 'saved');
    } catch (err) {
      notice.error(`The photo is shown, but no project could be saved for it: ${err.message}`);
    }
  }

  /** A painting of the project started: it joins the project's history and a reload follows it. */
  function paintingStarted(painting) {
    if (!project || paintings.some((p) => p.id === painting.id)) return;
    paintings.push({ id: painting.id });
    jobId = painting.id;
    save();
  }

  /** The running painting ended (done, failed or cancelled). */
  function paintingEnded() {
    if (!project || jobId === null) return;
    jobId = null;
    save();
  }

  // --- the bar's actions ------------------------------------------------------------------------------

  async function rename() {
    const name = ui.name.value.trim();
    if (!project || !name || name === project.name) {
      if (project) ui.name.value = project.name;
      return;
    }
    try {
      project = (await api.request('PATCH', `/projects/${project.id}`, { json: { name } })).body;
      document.title = `${project.name} · Painterly studio`;
      setStatus('Renamed', 'saved');
    } catch (err) {
      ui.name.value = project.name;
      notice.error(`The project could not be renamed: ${err.message}`);
    }
  }

  async function duplicate() {
    if (!project) return;
    await save();
    try {
      const copy = (await api.request('POST', `/projects/${project.id}/duplicate`, { json: {} })).body;
      window.location.assign(copy.studio_url);
    } catch (err) {
      notice.error(`The project could not be duplicated: ${err.message}`);
    }
  }

  async function remove() {
    if (!project) return;
    if (!window.confirm(`Delete “${project.name}” with its photo and paintings? This cannot be undone.`)) return;
    try {
      await api.request('DELETE', `/projects/${project.id}`);
      project = null;
      window.location.assign('/');
    } catch (err) {
      notice.error(`The project could not be deleted: ${err.message}`);
    }
  }

  async function importFile() {
    const file = ui.importInput.files?.[0];
    ui.importInput.value = '';
    if (!file) return;
    let data;
    try {
      data = JSON.parse(await file.text());
    } catch {
      notice.error(`“${file.name}” is not a project file: it is not JSON.`);
      return;
    }
    try {
      const created = (await api.request('POST', '/projects/import', { json: data })).body;
      window.location.assign(created.studio_url);
    } catch (err) {
      notice.error(`“${file.name}” could not be imported: ${err.message}`);
    }
  }

  function keydown(event) {
    if (!(event.ctrlKey || event.metaKey) || event.altKey || inTextField(event.target)) return;
    const key = event.key.toLowerCase();
    if (key === 'z' && !event.shiftKey) {
      event.preventDefault();
      undo.undo();
    } else if ((key === 'z' && event.shiftKey) || key === 'y') {
      event.preventDefault();
      undo.redo();
    }
  }

  const remover = combine([
    ...EDIT_EVENTS.map((type) => listen(document, type, scheduleCheck, { capture: true })),
    listen(document, 'keydown', keydown),
    listen(ui.undo, 'click', () => undo.undo()),
    listen(ui.redo, 'click', () => undo.redo()),
    listen(ui.name, 'change', rename),
    listen(ui.name, 'keydown', (event) => {
      if (event.key === 'Enter') {
        event.preventDefault();
        ui.name.blur();
      }
    }),
    listen(ui.duplicate, 'click', duplicate),
    listen(ui.remove, 'click', remove),
    listen(ui.importInput, 'change', importFile),
    listen(window, 'pagehide', () => { if (project) save(); }),
    // Back / forward between projects (an upload pushes the new project's URL): open what the URL says.
    listen(window, 'popstate', () => window.location.reload()),
  ]);
  const interval = window.setInterval(check, CHECK_EVERY_MS);

  return {
    /** Open the project of the page's URL, or list the projects (the start page). */
    async start() {
      const id = projectIdFromPath(window.location.pathname);
      if (id) return open(id);
      await showList();
      undo.reset();
      return false;
    },
    photoUploaded,
    paintingStarted,
    paintingEnded,
    /** The open project's id, or null. */
    current: () => project?.id ?? null,
    /** True while a project is being restored (its edits are not edits of the person). */
    restoring: () => restoring,
    undo: () => undo.undo(),
    redo: () => undo.redo(),
    flush: () => save(),
    destroy() {
      remover();
      window.clearInterval(interval);
      window.clearTimeout(saveTimer);
      window.clearTimeout(checkTimer);
    },
  };
}
