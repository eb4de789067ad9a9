/**
 * The editor page: wires the modules together and holds the little state they share (the current photo,
 * the chosen painter and preset, the running job).
 *
 * The style panel comes from the painter registry (painters.js): the painter picker, its presets
 * (presets.js) and its parameters' controls (params.js). The painter's `options` decide which other panels
 * apply (stroke order, lighting, regions, field, the Detail / Density brush) and which fields a painting
 * request carries.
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
import {
  createPainterPicker, loadPainters, PRESETS_PAINTER, showPanelUse, styleLabel, takes,
} from './painters.js';
import { createPresetGallery } from './presets.js';
import { createCompare, createResultView } from './result.js';
import { createField } from './field.js';
import { createOverlay } from './overlay.js';
import { createPainted, MAPS, paintedOption } from './painted.js';
import { createSalience } from './salience.js';
import { createRegions } from './regions.js';
import { createScope } from './scope.js';
import { setupKeys } from './keys.js';
import { precheck, setupUpload } from './upload.js';
import { createViewer } from './viewer.js';
import { createEvolve } from './evolve.js';
import { watchWarmup } from './warmup.js';
import { createBlend } from './blend.js';
import { createPreview } from './preview.js';
import { loadPhotoThumbnails } from './thumbnails.js';
import { createExport } from './export.js';
import { createTimelapse } from './timelapse.js';
import { createProjects } from './project.js';

/** The preset chosen at first when the first painter has it. */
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
  'history-list', 'history-empty', 'history-refresh', 'painter-select', 'painter-description',
  'preview-badge', 'blend-slider', 'blend-value',
]);

const studio = byIds(['stage-overlay', 'regions', 'field', 'salience', 'regions-card', 'field-card', 'regions-unused',
  'field-unused', 'painted', 'painted-card', 'painted-unused', 'painted-heading']);

const state = {
  image: null, // {id, width, height, content_url, name}
  painters: [], // the registry (painters.js), each with its parameters, presets and options
  registry: true, // false for a server without GET /api/v1/painters: one painter, the old request shape
  painterName: null,
  presets: [], // the chosen painter's
  presetName: null, // null for a painter without presets: its defaults are the base
  // The preset and changed values of the whole picture; while a region is selected, the gallery and the
  // parameters show (and edit) that region's style instead, and these stay as they were.
  globalStyle: {},
  shownPreset: null,
  uploading: false,
  job: null, // the running startPainting() handle
  shown: null, // the painting resource shown in the result card
  projectOptions: null, // the options a project was restored with, kept while the inputs hold a typo
};

const notice = createNotice({ box: ui.notice, text: ui.noticeText, close: ui.noticeClose });
let overlay = null;
const viewer = createViewer(ui.stage, {
  onViewChange: (view) => {
    ui.zoomLevel.textContent = `${Math.round(view.scale * 100)} %`;
    overlay?.redraw();
  },
});
overlay = createOverlay({ canvas: studio.stageOverlay, stage: ui.stage, wrap: ui.stageWrap, viewer });
let regions = null; // the Regions panel, made once the parameters are known
let loadingStyle = false; // true while the controls are being filled, not edited
const field = createField(studio.field, {
  api, overlay, stage: ui.stage, notice,
  onArm: (kind) => {
    if (!kind) return;
    regions?.setTool('select');
    painted.disarm();
  },
  onChange: () => preview.schedule(),
});
// The Detail / Density brush (painted.js): the map of the chosen painter's `weights` or `density` option.
const painted = createPainted(studio.painted, {
  overlay, stage: ui.stage, title: studio.paintedHeading,
  onArm: (on) => {
    if (!on) return;
    regions?.setTool('select');
    field.setEditable(false);
  },
  onChange: () => {
    updatePaintButton();
    preview.schedule();
  },
});
const salience = createSalience(studio.salience, {
  api, overlay, notice,
  getRequest: () => {
    const read = options.read();
    if (!read.ok) {
      notice.error(read.message);
      read.input.focus();
      return null;
    }
    return state.image ? paintingRequest(read.values) : null;
  },
  onResult: (painting) => {
    showResult(painting).catch((err) => notice.error(`The painting could not be shown: ${err.message}`));
    history.refresh();
  },
});
const compare = createCompare({ container: ui.compare, slider: ui.compareSlider }, viewer);
const blend = createBlend({ slider: ui.blendSlider, output: ui.blendValue }, viewer);
// The instant preview (preview.js) of the settings Paint would send, after every change of them.
const preview = createPreview({
  api, viewer, stage: ui.stage, badge: ui.previewBadge,
  getRequest: () => {
    if (!state.image || !currentPainter()) return null;
    const read = options.read();
    return read.ok ? paintingRequest(read.values) : null;
  },
  onShow: () => compare.show(true),
});
let thumbnails = null; // the preset thumbnails painted from the photo (thumbnails.js) on their way

/** Paint the chosen painter's presets from the photo, one by one, over the sample thumbnails. */
function loadThumbnails() {
  thumbnails?.cancel();
  thumbnails = null;
  const painter = currentPainter();
  if (!state.image || !painter || !state.registry || !painter.presets.length) return;
  thumbnails = loadPhotoThumbnails(ui.presetGallery, {
    api, imageId: state.image.id, painter: painter.name, presets: painter.presets,
    maxSize: Number(ui.maxSizeInput.value) || undefined,
  });
}
const result = createResultView({
  empty: ui.resultEmpty, body: ui.resultBody, image: ui.resultImage, caption: ui.resultCaption,
  png: ui.downloadPng, svg: ui.downloadSvg, json: ui.downloadJson, facts: ui.resultFacts,
});
// Export (format, print size) and time-lapse of the shown painting (static/js/export.js, timelapse.js).
let shownPaintingImage = null;
const isOnStage = () => state.image?.id === state.shown?.parameters?.image_id;
const exporter = createExport(document.getElementById('export-panel'), api, { notice });
const timelapse = createTimelapse(document.getElementById('timelapse-panel'), api, {
  notice,
  showFrame: (frame) => { if (isOnStage()) { viewer.setPainting(frame); compare.show(true); } },
  restore: () => { if (isOnStage() && shownPaintingImage) viewer.setPainting(shownPaintingImage); },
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
let picker = null;
const history = createHistory({ list: ui.historyList, empty: ui.historyEmpty, refresh: ui.historyRefresh }, api, {
  labelFor: paintingLabel,
  onSelect: showEarlier,
  onDelete: (painting) => {
    if (state.shown?.id === painting.id) clearResult();
    notice.info('The painting was deleted.');
  },
  onError: (err) => notice.error(`The list of earlier paintings could not be updated: ${err.message}`),
});

/** The chosen painter's description (painters.js), or undefined before the painters are loaded. */
const currentPainter = () => state.painters.find((p) => p.name === state.painterName);

/** A preset of the chosen painter by name, or undefined. */
const presetNamed = (name) => state.presets.find((p) => p.name === name);

/** What the chosen style is called: a preset of the chosen painter, or else the painter. */
function presetLabel(name) {
  return styleLabel(state.painters, state.painterName, name);
}

/** What a painting resource is called: its preset's label, or else its painter's. */
function paintingLabel(painting) {
  return styleLabel(state.painters, painting.parameters?.painter, painting.parameters?.preset);
}

function updatePaintButton() {
  let reason = '';
  if (!currentPainter()) reason = 'Loading the styles…';
  else if (state.uploading) reason = 'Uploading the photo…';
  else if (!state.image) reason = 'Choose a photo first.';
  else if (state.job) reason = 'Painting…';
  ui.paintButton.disabled = Boolean(reason);
  const styled = regions?.requestPart();
  const regionNote = styled ? `, ${Object.keys(styled.styles).length} region style(s)` : '';
  ui.paintHint.textContent = reason
    || `${presetLabel(state.presetName)}${regionNote} on ${state.image.name}, ${state.image.width} × ${state.image.height} px.`;
}

function clearResult() {
  state.shown = null;
  shownPaintingImage = null;
  exporter.show(null);
  timelapse.show(null);
  result.clear();
  preview.clear();
  viewer.setPainting(null);
  compare.show(false);
}

function showPhoto(image, img) {
  const another = state.image?.id !== image.id; // a project reopening the evolution's photo keeps the evolution
  state.image = image;
  if (another) evolve?.photoChanged();
  viewer.setPhoto(img);
  regions?.setImage(image);
  field.setImage(image);
  painted.setImage(image);
  salience.setImage(image);
  clearResult();
  ui.dropHint.hidden = true;
  ui.photoInfo.textContent = `${image.name} · ${image.width} × ${image.height} px`;
  updatePaintButton();
  loadThumbnails();
  preview.schedule();
}

// --- photo ----------------------------------------------------------------------------------------------

/** The upload's progress in percent, in the notice (a new text only when the percent changes). */
function uploadProgress(file) {
  let shown = -1;
  return (fraction) => {
    const percent = Math.round(fraction * 100);
    if (percent === shown) return;
    shown = percent;
    notice.info(percent < 100 ? `Uploading “${file.name}”… ${percent} %`
      : `Uploaded “${file.name}” (100 %); the server is checking it…`);
  };
}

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
    const image = await api.uploadImage(file, { onProgress: uploadProgress(file) });
    notice.info(`Opening “${file.name}”…`);
    const img = await loadImage(image.display_url ?? image.content_url);
    await projects.flush(); // the open project keeps its last edits; the new photo starts a new one
    showPhoto({ ...image, name: file.name }, img);
    projects.photoUploaded(image, file.name);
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

// --- painter, presets and parameters --------------------------------------------------------------------

function summariseParams(count) {
  const label = presetLabel(state.shownPreset);
  const base = state.shownPreset ? label : `the defaults of ${label}`; // a painter without presets
  const region = regions?.selectedName();
  const prefix = region ? `${region}: ` : '';
  ui.paramsReset.disabled = count === 0;
  ui.paramsSummary.textContent = prefix + (count === 0
    ? `${state.shownPreset ? `The values of ${label}` : `The defaults of ${label}`}. Change any to make it your own.`
    : `${count} ${count === 1 ? 'value differs' : 'values differ'} from ${base}; only ${count === 1 ? 'it is' : 'these are'} sent.`);
}

/** The parameters changed: they belong to the selected regions, or else to the whole picture. */
function describeChanges(count) {
  summariseParams(count);
  if (loadingStyle || !params) return;
  if (regions?.hasSelection()) regions.assign({ preset: state.shownPreset, style: params.overrides() });
  else state.globalStyle = params.overrides();
  updatePaintButton();
  preview.schedule();
}

/** The full parameters a preset of the chosen painter gives (its defaults for null). */
function baseOf(name) {
  return presetNamed(name)?.params ?? currentPainter()?.defaults ?? {};
}

function choosePreset(name) {
  const preset = presetNamed(name);
  if (!preset) return;
  if (!regions?.hasSelection()) state.presetName = name;
  state.shownPreset = name;
  params?.setBase(preset.params); // tells describeChanges, which keeps the choice
  updatePaintButton();
}

/** Show a region's style in the gallery and the parameters (null: the whole picture's). */
function showStyle(entry) {
  refreshScope();
  const name = entry?.preset ?? state.presetName;
  if (!params || (name !== null && !presetNamed(name))) return;
  const style = entry ? entry.style : state.globalStyle;
  loadingStyle = true;
  try {
    state.shownPreset = name;
    if (name !== null) gallery?.select(name);
    params.setBase(baseOf(name));
    params.setValues(style);
  } finally {
    loadingStyle = false;
  }
  summariseParams(Object.keys(params.overrides()).length);
}

/**
 * Which panels and options the chosen painter uses: the others are disabled, and say so.
 *
 * Region styles need both `regions` and `style_map`; the field designer needs `field`.
 */
function applyPainterOptions(painter) {
  options.setUsed({ ordering: takes(painter, 'ordering'), lighting: takes(painter, 'lighting') }, painter.label);
  const usesRegions = takes(painter, 'regions') && takes(painter, 'style_map');
  regions?.setUsed(usesRegions, painter.parameters);
  showPanelUse({ card: studio.regionsCard, body: studio.regions, note: studio.regionsUnused }, usesRegions,
    `${painter.label} does not use regions or region styles: it paints the whole photo with the parameters `
    + 'on the left. Regions drawn here are kept for the painters that use them.');
  params?.setGroupDisabled('lighting', !takes(painter, 'lighting') || !ui.lightingInput.checked);
  salience.setPainter(painter);
  const usesField = takes(painter, 'field');
  field.setUsed(usesField);
  field.setRegions(regions?.current() ?? null);
  showPanelUse({ card: studio.fieldCard, body: studio.field, note: studio.fieldUnused }, usesField,
    `${painter.label} does not use the field designer: its strokes do not follow a designed field. `
    + 'Elements placed here are kept for the painters that use them.');
  const map = paintedOption(painter);
  painted.setOption(map);
  showPanelUse({ card: studio.paintedCard, body: studio.painted, note: studio.paintedUnused }, Boolean(map),
    `${painter.label} does not use a painted detail or density map: it decides by itself how much detail `
    + 'each part of the photo gets. Maps painted here are kept for the painters that use them.');
  if (!map) studio.paintedHeading.textContent = `${MAPS.weights.title} / ${MAPS.density.title}`;
  refreshScope();
}

// The Style card's scope switch (scope.js): the whole picture, or the selected region.
const scope = createScope(document.getElementById('style-scope'), {
  onWhole: () => regions?.deselect(),
  onRegion: (name) => regions?.selectName(name),
});

function refreshScope() {
  const painter = currentPainter();
  scope.update({
    selected: regions?.selectedNames() ?? [],
    exists: (name) => Boolean(regions?.hasRegion(name)),
    used: Boolean(painter && takes(painter, 'regions') && takes(painter, 'style_map')),
  });
}

/**
 * Make `name` the painter of the whole picture: its presets in the gallery, its parameters' controls, its
 * options. With `preset`, that preset is chosen (else the default one, or the painter's first).
 */
function choosePainter(name, { preset } = {}) {
  const painter = state.painters.find((p) => p.name === name);
  if (!painter) return false;
  regions?.deselect(); // what follows is the whole picture's style
  state.painterName = name;
  state.presets = painter.presets;
  const wanted = [preset, DEFAULT_PRESET].find((p) => p && painter.presets.some((q) => q.name === p));
  state.presetName = wanted ?? painter.presets[0]?.name ?? null;
  state.shownPreset = state.presetName;
  state.globalStyle = {};
  picker?.select(name);

  loadingStyle = true;
  try {
    params?.destroy();
    params = createParams(ui.params, painter.parameters, { onChange: describeChanges });
    gallery?.destroy();
    gallery = createPresetGallery(ui.presetGallery, painter.presets, {
      selected: state.presetName,
      onSelect: choosePreset,
      empty: `${painter.label} has no presets: it starts from its own defaults. Change any parameter below.`,
    });
    params.setBase(baseOf(state.presetName));
  } finally {
    loadingStyle = false;
  }
  applyPainterOptions(painter);
  summariseParams(0);
  updatePaintButton();
  loadThumbnails();
  preview.schedule();
  return true;
}

function createRegionsPanel(parameters) {
  regions = createRegions(studio.regions, {
    api, overlay, stage: ui.stage, notice, parameters,
    onSelect: showStyle,
    onChange: () => {
      field.setRegions(regions.current());
      refreshScope();
      updatePaintButton();
      preview.schedule();
    },
    onToolChange: (tool) => {
      field.setEditable(tool === 'select');
      if (tool !== 'select') painted.disarm();
    },
    baseStyle: () => {
      const style = regions?.hasSelection() || !params ? state.globalStyle : params.overrides();
      return Object.keys(style).length ? { preset: state.presetName, style } : { preset: state.presetName };
    },
  });
  if (state.image) regions.setImage(state.image);
}

async function loadStyles() {
  try {
    const { painters, registry } = await loadPainters(api);
    state.painters = painters;
    state.registry = registry;
    picker = createPainterPicker({ select: ui.painterSelect, description: ui.painterDescription }, painters, {
      selected: painters[0].name,
      onSelect: (name) => choosePainter(name),
    });
    createRegionsPanel(painters[0].parameters);
    choosePainter(painters[0].name);
    evolve.setSpaces(painters, { registry });
  } catch (err) {
    ui.presetGallery.textContent = '';
    notice.error(`The styles could not be loaded: ${err.message}`);
  }
  updatePaintButton();
}

// --- painting -------------------------------------------------------------------------------------------

async function showResult(painting) {
  const img = await result.show(painting, { presetLabel: paintingLabel(painting) });
  state.shown = painting;
  shownPaintingImage = img;
  exporter.show(painting);
  timelapse.show(painting);
  if (state.image?.id === painting.parameters?.image_id) {
    preview.showFull();
    blend.reset();
    viewer.setPainting(img);
    compare.show(true);
  }
  history.markCurrent(painting.id);
}

/**
 * The body of POST /api/v1/paintings for the chosen painter: `painter`, `preset` and the changed `params`
 * (a server without the registry: `preset` and `style`), and only the options the painter takes.
 */
function paintingRequest(values) {
  const painter = currentPainter();
  const changed = params && !regions?.hasSelection() ? params.overrides() : state.globalStyle;
  const request = { image_id: state.image.id, max_size: values.max_size };
  if (values.seed !== undefined) request.seed = values.seed;
  if (state.registry) {
    request.painter = painter.name;
    if (state.presetName !== null) request.preset = state.presetName;
    if (Object.keys(changed).length) request.params = changed;
  } else {
    request.preset = state.presetName;
    if (Object.keys(changed).length) request.style = changed;
  }
  if (takes(painter, 'ordering')) request.ordering = values.ordering;
  if (takes(painter, 'lighting')) request.lighting = values.lighting;
  if (takes(painter, 'salience_model')) request.salience_model = salience.model();
  const design = field.requestPart(); // {} unless the painter takes the field
  const regionPart = regions?.requestPart(); // null unless the painter takes region styles
  if (regionPart) {
    request.regions = regionPart;
  } else if (design.zero_field_regions && regions?.current()) {
    // Region ids need the segmentation; an empty entry gives region 0, and so every region, the picture's style.
    request.regions = { segmentation_id: regions.current().segmentationId, styles: { 0: {} } };
  }
  return Object.assign(request, design, painted.requestPart()); // {} unless the painter takes a painted map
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
  const request = paintingRequest(read.values);

  let listed = false;
  const job = startPainting(api, request, {
    onUpdate: (painting) => {
      renderJob(jobView, painting);
      if (!listed) {
        listed = true;
        history.refresh(); // the new job shows in the list while it runs
        projects.paintingStarted(painting);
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
        notice.success(`Painted in the ${paintingLabel(painting)} style. `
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
    projects.paintingEnded();
    updatePaintButton();
    history.refresh();
  }
}

/** Show the control a refused request blames ("params.opacity", "style.opacity", "seed", ...), if any. */
function pointAtField(field, message) {
  if (!field) return;
  const regionStyle = /^regions\.styles\.(\d+)\.style\.(\w+)$/.exec(field);
  const own = /^(?:params|style)\.(\w+)$/.exec(field);
  if (regionStyle && regions?.selectRegion(Number(regionStyle[1]))) params?.flag(regionStyle[2], message);
  else if (own) params?.flag(own[1], message);
  else if (field === 'painter' || field === 'preset') ui.painterSelect.focus();
  else if (!painted.flag(field)) options.flag(field);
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
      const img = await loadImage(image.display_url ?? image.content_url);
      showPhoto({ ...image, name: `photo ${image.width} × ${image.height}` }, img);
    }
    await showResult(painting);
    renderJob(jobView, null);
    notice.info(`Showing the ${paintingLabel(painting)} painting. Paint again to make a new one.`);
  } catch (err) {
    notice.error(`That painting cannot be shown: ${err.message}`);
  }
}

/**
 * "Use these settings": the shown painting's painter, preset, exact parameters and options go back into
 * the controls (an evolved painting's are those of the candidate it was painted from).
 */
function reuseSettings() {
  const painting = state.shown;
  const parameters = painting?.parameters;
  if (!parameters) return;
  const name = parameters.painter ?? PRESETS_PAINTER; // a server without the registry paints layered only
  if (!choosePainter(name, { preset: parameters.preset })) {
    notice.error(`This painting was made by the painter “${name}”, which this studio does not offer.`);
    return;
  }
  const values = parameters.params ?? parameters.style ?? {};
  const known = parameters.preset == null || presetNamed(parameters.preset);
  params?.setValues(values);
  options.setValues(parameters);
  if (state.image?.id === parameters.image_id) painted.setValues(parameters);
  notice.info(known
    ? 'The controls now hold the settings of this painting.'
    : `The controls now hold the values of this painting; its preset “${parameters.preset}” is not offered here.`);
}

// --- wiring ---------------------------------------------------------------------------------------------

setupUpload({ input: ui.fileInput, dropTarget: ui.stageWrap, onFile: handleFile });
listen(ui.paintForm, 'submit', paint);
// Any other control of the form (options, seed, size, ordering, lighting, presets) changes the preview.
for (const type of ['input', 'change']) {
  listen(ui.paintForm, type, (event) => {
    if (event.target !== ui.fileInput) preview.schedule();
  });
}
listen(ui.maxSizeInput, 'change', loadThumbnails);
setupKeys({
  form: ui.paintForm, paintButton: ui.paintButton,
  onEscape: () => {
    if (!regions?.hasSelection()) return false;
    regions.deselect();
    return true;
  },
});
listen(ui.jobCancel, 'click', cancelPainting);
listen(ui.paramsReset, 'click', () => params?.reset());
// Clicking the preset already shown fires no change; for a selected region it still means "this style".
listen(ui.presetGallery, 'click', (event) => {
  const card = event.target.closest('.preset');
  if (card && params && regions?.hasSelection() && card.dataset.preset === state.shownPreset) {
    regions.assign({ preset: state.shownPreset, style: params.overrides() });
  }
});
listen(ui.resultReuse, 'click', reuseSettings);
listen(ui.zoomIn, 'click', () => viewer.zoomIn());
listen(ui.zoomOut, 'click', () => viewer.zoomOut());
listen(ui.zoomFit, 'click', () => viewer.fit());
listen(ui.stage, 'pointermove', (event) => {
  const pixel = viewer.pixelAt(eventPoint(ui.stage, event));
  ui.stageHint.textContent = pixel ? `x ${pixel.x}, y ${pixel.y}` : STAGE_HINT;
});
listen(ui.stage, 'pointerleave', () => { ui.stageHint.textContent = STAGE_HINT; });

// --- evolve (static/js/evolve.js) --------------------------------------------------------------------------

const evolveUi = byIds(['evolve-toggle', 'evolve', 'evolve-space', 'evolve-seed', 'evolve-model', 'evolve-start',
  'evolve-undo', 'evolve-best', 'evolve-generation', 'evolve-ratings', 'evolve-status', 'evolve-grid',
  'evolve-plot', 'evolve-multi', 'evolve-next', 'evolve-history', 'main']);
const evolve = createEvolve({
  root: evolveUi.evolve, space: evolveUi.evolveSpace, seed: evolveUi.evolveSeed, model: evolveUi.evolveModel,
  start: evolveUi.evolveStart, undo: evolveUi.evolveUndo, best: evolveUi.evolveBest,
  generation: evolveUi.evolveGeneration, ratings: evolveUi.evolveRatings, status: evolveUi.evolveStatus,
  grid: evolveUi.evolveGrid, plot: evolveUi.evolvePlot, multi: evolveUi.evolveMulti, next: evolveUi.evolveNext,
  history: evolveUi.evolveHistory, maxSize: ui.maxSizeInput,
}, api, { getImage: () => state.image, notice, onFinish: paintEvolved, restoreImage: restorePhoto });

/** Put the photo `imageId` back on the stage (a resumed evolution's). */
async function restorePhoto(imageId, name) {
  const image = await api.getImage(imageId);
  const img = await loadImage(image.display_url ?? image.content_url);
  showPhoto({ ...image, name: name ?? `photo ${image.width} × ${image.height}` }, img);
}

function setEvolving(on) {
  evolveUi.evolve.hidden = !on;
  evolveUi.main.classList.toggle('is-evolving', on);
  evolveUi.evolveToggle.setAttribute('aria-pressed', on ? 'true' : 'false');
  evolveUi.evolveToggle.textContent = on ? 'Back to the canvas' : 'Evolve';
  if (on) evolve.redraw();
}

/**
 * "Use this one": paint the chosen candidate at full size and show it with the job and result views. A
 * reloaded project follows its running painting the same way (`begin` then fetches it).
 */
async function paintEvolved(begin, { doneText = 'The evolved painting is ready at full size.' } = {}) {
  if (state.job) {
    notice.info('A painting is already running; wait for it to finish.');
    return;
  }
  setEvolving(false);
  const job = startPainting({ ...api, createPainting: begin }, null, {
    onUpdate: (painting) => {
      renderJob(jobView, painting);
      projects.paintingStarted(painting);
    },
  });
  state.job = job;
  updatePaintButton();
  renderJob(jobView, { status: 'queued', progress: 0, stage: null });
  ui.jobCancel.disabled = false;
  try {
    const painting = await job.done;
    if (painting.status === 'done') {
      await showResult(painting);
      notice.success(doneText);
    } else if (painting.status === 'failed') {
      notice.error(`The painting failed: ${painting.error?.message ?? 'no reason was given.'}`);
    } else {
      notice.info('The painting was cancelled.');
    }
  } catch (err) {
    if (err.name !== 'AbortError') {
      renderJob(jobView, null);
      notice.error(`The painting could not be started: ${err.message}`);
    }
  } finally {
    state.job = null;
    projects.paintingEnded();
    updatePaintButton();
    history.refresh();
  }
}

listen(evolveUi.evolveToggle, 'click', () => setEvolving(evolveUi.evolve.hidden));

// --- projects (static/js/project.js) and undo / redo ------------------------------------------------------

/** The project's document: what the person chose and edited (painter.project's format, without bytes). */
function projectDocument() {
  const read = options.read();
  const regionSnap = regions?.snapshot() ?? null;
  const design = field.snapshot();
  const drawn = regionSnap && (regionSnap.segmentationId || regionSnap.shapes.length);
  const ids = new Map((regionSnap?.regions ?? []).map((r) => [r.name, r.id]));
  return {
    painter: state.painterName ?? undefined, // undefined: not loaded yet (the format's default then)
    preset: state.presetName,
    params: { ...(params && !regions?.hasSelection() ? params.overrides() : state.globalStyle) },
    options: read.ok ? { ...read.values, seed: read.values.seed ?? null } : state.projectOptions ?? {},
    regions: drawn ? {
      segmentation_id: regionSnap.segmentationId, mode: regionSnap.mode, shapes: regionSnap.shapes,
      merges: regionSnap.merges, regions: regionSnap.regions, method: regionSnap.method ?? undefined,
      granularity: regionSnap.granularity ?? undefined,
      styles: Object.fromEntries(Object.entries(regionSnap.byId).map(([id, e]) => [id,
        e.style ? { preset: e.preset, params: e.style } : { preset: e.preset }])),
    } : null,
    elements: design.elements,
    zero_field_regions: design.zero.map((name) => ids.get(name) ?? (ids.size ? undefined : 0))
      .filter((id) => id !== undefined),
    maps: painted.requestPart(),
    studio: { zero_names: design.zero },
  };
}

/**
 * What makes two documents one undo step: everything but what the server adds to drawn regions later (the
 * segmentation's id and numbering); region styles count by region name. Automatic regions are their
 * segmentation.
 */
function undoKey(doc) {
  const saved = doc.regions;
  const regionsKey = saved && {
    mode: saved.mode, shapes: saved.shapes, merges: saved.merges,
    segmentation: saved.mode === 'shapes' ? null : saved.segmentation_id,
    styles: Object.entries(saved.styles ?? {}).map(([id, e]) => [saved.regions?.[Number(id)]?.name ?? id, e]).sort(),
  };
  return JSON.stringify({ ...doc, regions: regionsKey, zero_field_regions: null });
}

/** Put a project's document back into the controls (a reload, undo / redo). */
async function applyProjectDocument(doc) {
  regions?.deselect();
  if (doc.painter && doc.painter !== state.painterName) {
    choosePainter(doc.painter, { preset: doc.preset ?? undefined });
  } else if (doc.preset && doc.preset !== state.presetName && presetNamed(doc.preset)) {
    choosePreset(doc.preset);
    gallery?.select(doc.preset);
  }
  params?.reset();
  params?.setValues(doc.params ?? {});
  if (doc.options) {
    options.setValues(doc.options);
    if (doc.options.seed === null) ui.seedInput.value = '';
    state.projectOptions = doc.options;
  }
  const saved = doc.regions;
  const byName = {};
  for (const [id, entry] of Object.entries(saved?.styles ?? {})) {
    const name = saved.regions?.[Number(id)]?.name;
    if (name) byName[name] = { preset: entry.preset ?? state.presetName, style: { ...(entry.params ?? {}) } };
  }
  const wanted = {
    segmentationId: saved?.segmentation_id ?? null, mode: saved?.mode ?? null, shapes: saved?.shapes ?? [],
    merges: saved?.merges ?? [], styles: byName,
  };
  const now = regions?.snapshot();
  if (regions && JSON.stringify([wanted.segmentationId, wanted.shapes, wanted.merges, wanted.styles])
      !== JSON.stringify([now.segmentationId, now.shapes, now.merges, now.styles])) {
    await regions.restore(wanted);
  }
  field.restore({ elements: doc.elements ?? [], zero: doc.studio?.zero_names ?? [] });
  if (doc.maps) painted.setValues(doc.maps);
  updatePaintButton();
}

const projectUi = byIds(['project-bar', 'project-name', 'project-status', 'undo-button', 'redo-button',
  'project-duplicate', 'project-export', 'project-delete', 'project-import-input', 'projects', 'projects-list',
  'projects-empty']);
const projects = createProjects({
  bar: projectUi.projectBar, name: projectUi.projectName, status: projectUi.projectStatus,
  undo: projectUi.undoButton, redo: projectUi.redoButton, duplicate: projectUi.projectDuplicate,
  exportLink: projectUi.projectExport, remove: projectUi.projectDelete, importInput: projectUi.projectImportInput,
  listSection: projectUi.projects, list: projectUi.projectsList, listEmpty: projectUi.projectsEmpty,
}, api, {
  capture: projectDocument,
  undoKey,
  apply: applyProjectDocument,
  openPhoto: restorePhoto,
  resumePainting: (id) => paintEvolved(() => api.getPainting(id), { doneText: 'The painting is finished.' }),
  showPainting: async (id) => showResult(await api.getPainting(id)),
  notice,
  ready: () => Boolean(currentPainter()),
  imageId: () => state.image?.id ?? null,
});

updatePaintButton();
const stylesLoaded = loadStyles();
history.refresh();
if (root.dataset.healthUrl) {
  watchWarmup({ url: root.dataset.healthUrl, hint: document.getElementById('warmup-hint') });
}
stylesLoaded.then(() => projects.start());
// A reload resumes the evolution that was open (its photo comes back with it).
evolve.resume().then((resumed) => { if (resumed) setEvolving(true); });
root.dataset.ready = 'true';
