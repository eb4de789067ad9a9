/**
 * The editor page: wires the modules together and holds the little state they share (the current photo,
 * the chosen preset, the running job).
 */

import { ApiError, createApi } from './api.js';
import { byIds, loadImage } from './dom.js';
import { listen } from './events.js';
import { eventPoint } from './geometry.js';
import { createHistory } from './history.js';
import { renderJob, startPainting } from './job.js';
import { createNotice } from './notice.js';
import { createOptions } from './options.js';
import { createParams } from './params.js';
import { createPresetGallery } from './presets.js';
import { createCompare, createResultView } from './result.js';
import { precheck, setupUpload } from './upload.js';
import { createViewer } from './viewer.js';

const DEFAULT_PRESET = 'impressionist';
const STAGE_HINT = 'Wheel to zoom, drag to pan.';

const root = document.getElementById('app');
const api = createApi(root.dataset.apiRoot || '/api/v1');
const maxUploadBytes = Number(root.dataset.maxUpload) || undefined;

const ui = byIds([
  'paint-form', 'file-input', 'photo-info', 'preset-gallery', 'params', 'params-reset', 'params-summary',
  'seed-input', 'seed-dice', 'max-size-input', 'ordering-select', 'lighting-input', 'lighting-state',
  'paint-button', 'paint-hint', 'notice', 'notice-text', 'notice-close', 'zoom-in', 'zoom-out', 'zoom-fit',
  'zoom-level', 'stage-hint', 'stage-wrap', 'stage', 'drop-hint', 'compare', 'compare-slider', 'job',
  'job-label', 'job-percent', 'job-progress', 'job-cancel', 'result-empty', 'result-body', 'result-image',
  'result-caption', 'result-reuse', 'download-png', 'download-svg', 'download-json', 'result-facts',
  'history-list', 'history-empty', 'history-refresh',
]);

const state = {
  image: null, // {id, width, height, content_url, name}
  presets: [],
  presetName: DEFAULT_PRESET,
  uploading: false,
  job: null, // the running startPainting() handle
  shown: null, // the painting resource shown in the result card
};

const notice = createNotice({ box: ui.notice, text: ui.noticeText, close: ui.noticeClose });
const viewer = createViewer(ui.stage, {
  onViewChange: (view) => { ui.zoomLevel.textContent = `${Math.round(view.scale * 100)} %`; },
});
const compare = createCompare({ container: ui.compare, slider: ui.compareSlider }, viewer);
const result = createResultView({
  empty: ui.resultEmpty, body: ui.resultBody, image: ui.resultImage, caption: ui.resultCaption,
  png: ui.downloadPng, svg: ui.downloadSvg, json: ui.downloadJson, facts: ui.resultFacts,
});
const jobView = {
  panel: ui.job, label: ui.jobLabel, percent: ui.jobPercent, progress: ui.jobProgress, cancel: ui.jobCancel,
};
let params = null;
let gallery = null;
const options = createOptions({
  seed: ui.seedInput, dice: ui.seedDice, maxSize: ui.maxSizeInput, ordering: ui.orderingSelect,
  lighting: ui.lightingInput, lightingState: ui.lightingState,
}, {
  onLightingChange: (on) => params?.setGroupDisabled('lighting', !on),
});
const history = createHistory({ list: ui.historyList, empty: ui.historyEmpty, refresh: ui.historyRefresh }, api, {
  labelFor: presetLabel,
  onSelect: showEarlier,
  onDelete: (painting) => {
    if (state.shown?.id === painting.id) clearResult();
    notice.info('The painting was deleted.');
  },
  onError: (err) => notice.error(`The list of earlier paintings could not be updated: ${err.message}`),
});

function presetLabel(name) {
  return state.presets.find((p) => p.name === name)?.label ?? name;
}

function updatePaintButton() {
  let reason = '';
  if (!state.presets.length) reason = 'Loading the styles…';
  else if (state.uploading) reason = 'Uploading the photo…';
  else if (!state.image) reason = 'Choose a photo first.';
  else if (state.job) reason = 'Painting…';
  ui.paintButton.disabled = Boolean(reason);
  ui.paintHint.textContent = reason
    || `${presetLabel(state.presetName)} on ${state.image.name}, ${state.image.width} × ${state.image.height} px.`;
}

function clearResult() {
  state.shown = null;
  result.clear();
  viewer.setPainting(null);
  compare.show(false);
}

function showPhoto(image, img) {
  state.image = image;
  viewer.setPhoto(img);
  clearResult();
  ui.dropHint.hidden = true;
  ui.photoInfo.textContent = `${image.name} · ${image.width} × ${image.height} px`;
  updatePaintButton();
}

// --- photo ----------------------------------------------------------------------------------------------

async function handleFile(file) {
  const problem = precheck(file, { maxBytes: maxUploadBytes });
  if (problem) {
    notice.error(problem);
    return;
  }
  state.uploading = true;
  ui.stageWrap.classList.add('is-busy');
  updatePaintButton();
  notice.info(`Uploading “${file.name}”…`);
  try {
    const image = await api.uploadImage(file);
    const img = await loadImage(image.content_url);
    showPhoto({ ...image, name: file.name }, img);
    notice.success(`“${file.name}” is ready (${image.width} × ${image.height} px). Pick a style and paint.`);
  } catch (err) {
    // A refusal by the server is shown in its own words; anything else is a failure on the way.
    notice.error(err instanceof ApiError && err.status !== 0
      ? `“${file.name}” was not accepted: ${err.message}`
      : `“${file.name}” could not be uploaded: ${err.message}`);
  } finally {
    state.uploading = false;
    ui.stageWrap.classList.remove('is-busy');
    updatePaintButton();
  }
}

// --- presets and parameters -----------------------------------------------------------------------------

function describeChanges(count) {
  const label = presetLabel(state.presetName);
  ui.paramsReset.disabled = count === 0;
  ui.paramsSummary.textContent = count === 0
    ? `The values of ${label}. Change any to make it your own.`
    : `${count} ${count === 1 ? 'value differs' : 'values differ'} from ${label}; only ${count === 1 ? 'it is' : 'these are'} sent.`;
}

function choosePreset(name) {
  const preset = state.presets.find((p) => p.name === name);
  if (!preset) return;
  state.presetName = name;
  params?.setBase(preset.style);
  updatePaintButton();
}

async function loadPresets() {
  try {
    const data = await api.listPresets();
    state.presets = Array.isArray(data.presets) ? data.presets : [];
    if (!state.presets.length) throw new Error('The server offers no presets.');
    if (!state.presets.some((p) => p.name === state.presetName)) state.presetName = state.presets[0].name;
    params = createParams(ui.params, data.parameters ?? [], { onChange: describeChanges });
    params.setGroupDisabled('lighting', !ui.lightingInput.checked);
    gallery = createPresetGallery(ui.presetGallery, state.presets, {
      selected: state.presetName, onSelect: choosePreset,
    });
    choosePreset(state.presetName);
  } catch (err) {
    ui.presetGallery.textContent = '';
    notice.error(`The styles could not be loaded: ${err.message}`);
  }
  updatePaintButton();
}

// --- painting -------------------------------------------------------------------------------------------

async function showResult(painting) {
  const img = await result.show(painting, { presetLabel: presetLabel(painting.parameters?.preset) });
  state.shown = painting;
  if (state.image?.id === painting.parameters?.image_id) {
    viewer.setPainting(img);
    compare.show(true);
  }
  history.markCurrent(painting.id);
}

async function paint(event) {
  event.preventDefault();
  if (ui.paintButton.disabled || !state.image || state.job) return;
  const read = options.read();
  if (!read.ok) {
    notice.error(read.message);
    read.input.focus();
    return;
  }
  const style = params ? params.overrides() : {};
  const request = { image_id: state.image.id, preset: state.presetName, ...read.values };
  if (Object.keys(style).length) request.style = style;

  let listed = false;
  const job = startPainting(api, request, {
    onUpdate: (painting) => {
      renderJob(jobView, painting);
      if (!listed) {
        listed = true;
        history.refresh(); // the new job shows in the list while it runs
      }
    },
  });
  state.job = job;
  updatePaintButton();
  renderJob(jobView, { status: 'queued', progress: 0, stage: null });
  ui.jobCancel.disabled = false;
  notice.clear();
  try {
    const painting = await job.done;
    if (painting.status === 'done') {
      try {
        await showResult(painting);
        notice.success(`Painted in the ${presetLabel(painting.parameters?.preset)} style. `
          + 'Move the slider over the canvas to compare it with the photo.');
      } catch (err) {
        notice.error(`The painting is finished but could not be shown: ${err.message}`);
      }
    } else if (painting.status === 'failed') {
      notice.error(`The painting failed: ${painting.error?.message ?? 'no reason was given.'}`);
    } else {
      notice.info('The painting was cancelled.');
    }
  } catch (err) {
    if (err.name !== 'AbortError') {
      renderJob(jobView, null);
      notice.error(`The painting could not be started: ${err.message}`);
      pointAtField(err.field, err.message);
    }
  } finally {
    state.job = null;
    updatePaintButton();
    history.refresh();
  }
}

/** Show the control a refused request blames ("style.opacity", "seed", ...), when there is one. */
function pointAtField(field, message) {
  if (!field) return;
  if (field.startsWith('style.')) params?.flag(field.slice('style.'.length), message);
  else options.flag(field);
}

async function cancelPainting() {
  const job = state.job;
  if (!job) return;
  ui.jobCancel.disabled = true;
  try {
    const { deleted } = await job.cancel();
    if (deleted) {
      renderJob(jobView, null);
      notice.info('The painting had just finished, so cancelling removed it.');
    }
  } catch (err) {
    ui.jobCancel.disabled = false;
    notice.error(`The painting could not be cancelled: ${err.message}`);
  }
}

// --- earlier paintings ----------------------------------------------------------------------------------

async function showEarlier(painting) {
  try {
    const imageId = painting.parameters?.image_id;
    if (imageId && state.image?.id !== imageId) {
      const image = await api.getImage(imageId);
      const img = await loadImage(image.content_url);
      showPhoto({ ...image, name: `photo ${image.width} × ${image.height}` }, img);
    }
    await showResult(painting);
    renderJob(jobView, null);
    notice.info(`Showing the ${presetLabel(painting.parameters?.preset)} painting. Paint again to make a new one.`);
  } catch (err) {
    notice.error(`That painting cannot be shown: ${err.message}`);
  }
}

function reuseSettings() {
  const painting = state.shown;
  if (!painting?.parameters) return;
  const { preset, style } = painting.parameters;
  if (state.presets.some((p) => p.name === preset)) {
    gallery?.select(preset);
    choosePreset(preset);
  }
  if (style) params?.setValues(style);
  options.setValues(painting.parameters);
  notice.info('The controls now hold the settings of this painting.');
}

// --- wiring ---------------------------------------------------------------------------------------------

setupUpload({ input: ui.fileInput, dropTarget: ui.stageWrap, onFile: handleFile });
listen(ui.paintForm, 'submit', paint);
listen(ui.jobCancel, 'click', cancelPainting);
listen(ui.paramsReset, 'click', () => params?.reset());
listen(ui.resultReuse, 'click', reuseSettings);
listen(ui.zoomIn, 'click', () => viewer.zoomIn());
listen(ui.zoomOut, 'click', () => viewer.zoomOut());
listen(ui.zoomFit, 'click', () => viewer.fit());
listen(ui.stage, 'pointermove', (event) => {
  const pixel = viewer.pixelAt(eventPoint(ui.stage, event));
  ui.stageHint.textContent = pixel ? `x ${pixel.x}, y ${pixel.y}` : STAGE_HINT;
});
listen(ui.stage, 'pointerleave', () => { ui.stageHint.textContent = STAGE_HINT; });

updatePaintButton();
loadPresets();
history.refresh();
root.dataset.ready = 'true';
