/**
 * The Regions panel: divide the photo into regions and give regions their own style.
 *
 * Data first: the panel's `state` (regions/state.js) is the only truth; the overlay layer
 * (regions/drawing.js) and the region list (regions/panel.js) are drawn from it and nothing else. The
 * tools (regions/tools.js) turn gestures into shapes, the server work (regions/segmentation.js) turns
 * shapes and merges into a segmentation, and regions/style-map.js shows a propagated style parameter.
 * This module builds those parts, wires the controls to them and answers the editor (main.js).
 */

import { listen, combine } from './events.js';
import { regionsLayer, createPictures } from './regions/drawing.js';
import { buildPanel, fillMapParameters, renderPanel } from './regions/panel.js';
import { createSegmentation } from './regions/segmentation.js';
import { createState, regionList, shownStyle, styledCount, stylesById, choose } from './regions/state.js';
import { createStyleMap } from './regions/style-map.js';
import { createTools } from './regions/tools.js';

/**
 * @param {HTMLElement} container the panel body; its contents are replaced
 * @param {{api: ReturnType<import('./api.js').createApi>, overlay: ReturnType<import('./overlay.js').createOverlay>,
 *          stage: HTMLCanvasElement, notice: ReturnType<import('./notice.js').createNotice>,
 *          parameters: object[], onSelect?: (entry: {preset: string, style: object}|null) => void,
 *          onChange?: () => void, onToolChange?: (tool: string) => void,
 *          baseStyle?: () => {preset?: string, style?: object}}} options
 *   `onSelect` is told the selected region's style (null: no region selected, or one without a style);
 *   `onChange` is told whenever the segmentation, its regions or their styles change.
 */
export function createRegions(container, {
  api, overlay, stage, notice, parameters, onSelect = () => {}, onChange = () => {},
  onToolChange = () => {}, baseStyle = () => ({}),
}) {
  const state = createState();
  const pictures = createPictures();
  const ui = buildPanel(container, parameters);
  const styleMap = createStyleMap(state, { api, pictures, ui, stage, overlay, notice, baseStyle });
  const segmentation = createSegmentation(state, {
    api, pictures, container, stage, overlay, notice, changed, onSelect,
  });
  const tools = createTools(state, {
    overlay, stage, notice, ui, addShape: segmentation.addShape, select, onToolChange,
  });

  let listRemovers = () => {};
  function renderList() {
    listRemovers();
    listRemovers = renderPanel(ui, state, {
      pick: (name, add) => select(name, { add }),
      clearStyle(region) {
        state.styles.delete(region.name);
        changed();
        if (state.selected[0] === region.name) onSelect(null);
        ui.list.querySelector(`[data-region="${region.id}"]`)?.focus();
      },
    });
    if (!styledCount(state) && state.showMap) styleMap.setShown(false);
  }

  /** The segmentation, its regions or their styles changed. */
  function changed() {
    renderList();
    onChange();
    if (state.showMap) styleMap.schedule();
  }

  /** Select one region by name (null: none); `add` toggles it in the selection. */
  function select(name, { add = false } = {}) {
    choose(state, name, { add });
    renderList();
    segmentation.refreshMask();
    onSelect(shownStyle(state));
  }

  const remove = combine([
    overlay.addLayer(regionsLayer(state, pictures, () => Number(ui.brushSize.value))),
    overlay.addPointerHandler(tools.pointerHandler),
    overlay.addTapHandler(tools.tap),
    listen(ui.granularity, 'input', () => {
      const text = Number(ui.granularity.value).toFixed(2);
      ui.granularityOut.textContent = text;
      ui.granularity.setAttribute('aria-valuetext', text);
    }),
    listen(ui.feather, 'input', () => {
      state.feather = Number(ui.feather.value);
      const text = state.feather ? `${state.feather} px` : 'sharp';
      ui.featherOut.textContent = text;
      ui.feather.setAttribute('aria-valuetext', text);
      onChange();
      if (state.showMap) styleMap.schedule();
    }),
    listen(ui.brushSize, 'input', () => {
      ui.brushOut.textContent = `${ui.brushSize.value} px`;
      ui.brushSize.setAttribute('aria-valuetext', `${ui.brushSize.value} px`);
    }),
    listen(ui.segment, 'click', () => segmentation.autoSegment({
      method: ui.method.value, granularity: Number(ui.granularity.value),
    })),
    ...[...ui.toolButtons].map(([name, button]) => listen(button, 'click', () => tools.setTool(name))),
    listen(ui.undo, 'click', segmentation.undoShape),
    listen(ui.merge, 'click', segmentation.merge),
    listen(ui.clear, 'click', segmentation.removeAll),
    listen(ui.showRegions, 'change', () => {
      state.showRegions = ui.showRegions.checked;
      overlay.redraw();
    }),
    listen(ui.showMap, 'change', () => styleMap.setShown(ui.showMap.checked)),
    listen(ui.mapParam, 'change', () => { if (state.showMap) styleMap.schedule(); }),
    listen(stage, 'keydown', tools.keydown),
    listen(stage, 'pointerleave', () => {
      state.hover = null;
      overlay.redraw();
    }),
  ]);

  tools.setTool('select');
  renderList();
  ui.segment.disabled = true;

  return {
    /** A new photo: every region, shape and style of the previous one is dropped. */
    setImage(image) {
      state.image = image ? { id: image.id, width: image.width, height: image.height } : null;
      ui.segment.disabled = !image;
      segmentation.removeAll();
    },

    /**
     * Whether the chosen painter takes regions. While it does not, nothing is drawn or picked on the photo,
     * the selection and the map are dropped, and the regions and their styles are kept for painters that do.
     *
     * @param {boolean} on
     * @param {object[]} [parameters] the painter's parameters, offered on the map
     */
    setUsed(on, parameters) {
      if (on && parameters) fillMapParameters(ui, parameters);
      if (state.used === on) return;
      if (!on) {
        tools.setTool('select');
        if (state.showMap) styleMap.setShown(false);
        if (state.selected.length) select(null);
      }
      state.used = on;
      overlay.redraw();
    },

    /** Select no region: the style controls show the whole picture's style again. */
    deselect() {
      if (state.selected.length) select(null);
    },

    /** True while at least one region is selected: style edits then go to the selection. */
    hasSelection: () => state.selected.length > 0,

    /** Select one region by id (its style is then shown); false when there is no such region. */
    selectRegion(id) {
      const region = regionList(state).find((r) => r.id === id);
      if (!region) return false;
      select(region.name);
      return true;
    },

    /** Name of the region whose style is shown, or null. */
    selectedName: () => state.selected[0] ?? null,

    /** The names of the selected regions (the first is the one whose style is shown). */
    selectedNames: () => [...state.selected],

    /** Whether the current segmentation has a region of this name. */
    hasRegion: (name) => regionList(state).some((r) => r.name === name),

    /** Select one region by name; false when there is no such region. */
    selectName(name) {
      if (!regionList(state).some((r) => r.name === name)) return false;
      select(name);
      return true;
    },

    /**
     * Give every selected region a style (a preset and the values changed from it).
     *
     * @param {{preset: string, style: Record<string, number>}} entry
     */
    assign(entry) {
      if (!state.selected.length) return;
      for (const name of state.selected) state.styles.set(name, { preset: entry.preset, style: { ...entry.style } });
      changed();
    },

    /** The painting request's "regions", or null when no region has a style (or regions are not used). */
    requestPart() {
      if (!state.used) return null;
      const styles = stylesById(state);
      if (!state.segmentation || !Object.keys(styles).length) return null;
      const part = { segmentation_id: state.segmentation.id, styles };
      if (state.feather) part.feather = state.feather;
      return part;
    },

    /** Regions for the Field panel: {segmentationId, regions: [{id, name, color}]} or null. */
    current() {
      return state.segmentation && state.used
        ? { segmentationId: state.segmentation.id, regions: regionList(state).map((r) => ({ ...r })) } : null;
    },

    /**
     * The regions as a project saves them (project.js): how they were made (the shapes drawn, the merges made
     * on them), the segmentation that holds them, its regions and each styled region's style by id and name.
     */
    snapshot() {
      const seg = state.segmentation;
      const styles = {};
      for (const [name, entry] of state.styles) styles[name] = { preset: entry.preset, style: { ...entry.style } };
      return {
        segmentationId: seg?.id ?? null, mode: state.mode, shapes: state.shapes.map((s) => ({ ...s })),
        merges: state.merges.map((g) => [...g]), regions: regionList(state).map(({ id, name, color }) => ({ id, name, color })),
        styles, byId: stylesById(state), method: seg?.method ?? null, granularity: seg?.granularity ?? null,
      };
    },

    /**
     * Put saved regions back: the segmentation `segmentationId` is loaded again (or, when it is gone, the
     * shapes are drawn again), then the styles are given back by region name.
     *
     * @returns {Promise<void>} settled once the regions are shown
     */
    async restore(snap) {
      const same = JSON.stringify([snap?.shapes ?? [], snap?.merges ?? []])
        === JSON.stringify([state.shapes, state.merges]);
      if (!snap?.segmentationId && !(snap?.shapes ?? []).length) {
        if (state.segmentation || state.shapes.length) segmentation.removeAll();
        return;
      }
      state.mode = snap.mode ?? null;
      state.shapes = (snap.shapes ?? []).map((s) => ({ ...s }));
      state.merges = (snap.merges ?? []).map((g) => [...g]);
      const styles = new Map(Object.entries(snap.styles ?? {}).map(([n, e]) => [n, { preset: e.preset, style: { ...e.style } }]));
      if (!snap.segmentationId) {
        await segmentation.reload(null, { replay: true }); // only the shapes are known (an imported file's)
      } else if (snap.segmentationId !== state.segmentation?.id || (!same && state.mode === 'shapes')) {
        await segmentation.reload(snap.segmentationId, { replay: state.mode === 'shapes' && !same });
      }
      state.styles = styles;
      changed();
      onSelect(shownStyle(state));
    },

    setTool: tools.setTool,

    destroy() {
      remove();
      listRemovers();
      segmentation.destroy();
      styleMap.destroy();
    },
  };
}
