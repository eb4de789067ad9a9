/**
 * The Regions panel's data, and the questions asked of it. No DOM here: the overlay layer (drawing.js),
 * the list (panel.js) and the requests (segmentation.js, style-map.js) all read this one object.
 *
 * `state` holds the segmentation resource the server answered, the shapes drawn (replayed by the server
 * with RegionMap.from_shapes, so the label map is always rebuilt from this list), the merges made on top of
 * them, the selection and the per-region styles. Shapes drawn over an automatic segmentation are replayed
 * over it (`base`, the automatic segmentation's resource, kept as it was): they cut new regions out of its
 * segments, and taking the last one back shows the segmentation again.
 *
 * Per-region styles are kept by region *name*: ids are renumbered whenever the shapes are replayed, names
 * are not (every drawn region gets a unique name here). They become ids only in the painting request
 * (`stylesById`).
 */

/** The panel's data before any photo. */
export function createState() {
  return {
    image: null, // {id, width, height}
    segmentation: null, // the server's resource
    mode: null, // 'auto' | 'shapes'
    base: null, // the automatic segmentation the shapes are drawn over, or null
    shapes: [],
    merges: [], // [[name, ...]] replayed after the shapes
    labels: null, // {width, height, labels: Uint16Array} of the current segmentation
    selected: [], // region names, the first is the one whose style is shown
    styles: new Map(), // region name -> {preset, style}
    used: true, // false while the chosen painter takes no regions: nothing is drawn or picked on the photo
    tool: 'select',
    draft: null, // the shape being drawn: {type, points, radius?}
    pending: [], // shapes sent, not answered yet
    hover: null, // the image point under the pointer while a drawing tool is chosen
    showRegions: true,
    showMap: false,
    feather: 0, // the painting's soft region borders, in pixels of the painting
    nextName: 1,
    // How many times the panel was reset (a new photo, "Remove regions"). Server work stamps it when it is
    // asked for, and an answer stamped before the last reset is dropped: it belongs to a photo or a set of
    // regions that is gone.
    resets: 0,
  };
}

/** The regions of the current segmentation ([] without one). */
export const regionList = (state) => state.segmentation?.regions ?? [];

/** The id a region name has in the current segmentation, or undefined. */
export const idOf = (state, name) => regionList(state).find((r) => r.name === name)?.id;

/** The region names of the current segmentation. */
export const regionNames = (state) => new Set(regionList(state).map((r) => r.name));

/** The style of the region whose style is shown (the first selected), or null. */
export const shownStyle = (state) => (state.selected.length ? (state.styles.get(state.selected[0]) ?? null) : null);

/** How many regions of the current segmentation have a style of their own. */
export const styledCount = (state) => regionList(state).filter((r) => state.styles.has(r.name)).length;

/** The region at an image point, or null outside the image or without labels. */
export function regionAt(state, point) {
  const { labels } = state;
  if (!labels) return null;
  const col = Math.round(point.x);
  const row = Math.round(point.y);
  if (col < 0 || row < 0 || col >= labels.width || row >= labels.height) return null;
  const id = labels.labels[row * labels.width + col];
  return regionList(state).find((r) => r.id === id) ?? null;
}

/**
 * Region ids as the shapes replay numbers them before renumbering: the base segmentation's regions (or 0,
 * the background, without one), then the drawn ones by creation.
 */
export function replayId(state, name) {
  const created = state.base ? state.base.regions.map((r) => r.name) : ['background'];
  for (const shape of state.shapes) {
    if (shape.type !== 'eraser' && (shape.region === undefined || shape.region === 'new')) created.push(shape.name);
  }
  const id = created.indexOf(name);
  return id < 0 ? null : id;
}

/** A region name no region and no shape has yet ("Region 3"). */
export function newName(state) {
  // Case-blind: an automatic segmentation names its regions "region 1", "region 2", ...
  const taken = new Set([...regionNames(state), ...state.shapes.map((s) => s.name).filter(Boolean)]
    .map((n) => n.toLowerCase()));
  let name;
  do {
    name = `Region ${state.nextName}`;
    state.nextName += 1;
  } while (taken.has(name.toLowerCase()));
  return name;
}

/** The styles keyed by region id, as the painting request's "regions.styles" wants them. */
export function stylesById(state) {
  const out = {};
  for (const region of regionList(state)) {
    const entry = state.styles.get(region.name);
    if (!entry) continue;
    out[String(region.id)] = Object.keys(entry.style).length
      ? { preset: entry.preset, style: { ...entry.style } } : { preset: entry.preset };
  }
  return out;
}

/**
 * Change the selection: `name` alone, or toggled in it with `add`; null selects nothing.
 *
 * @param {string|null} name
 */
export function choose(state, name, { add = false } = {}) {
  if (name === null) {
    state.selected = [];
  } else if (add) {
    state.selected = state.selected.includes(name)
      ? state.selected.filter((n) => n !== name) : [...state.selected, name];
  } else {
    state.selected = [name];
  }
}

/** Take a segmentation resource; styles and selected names of regions it no longer has are dropped. */
export function adopt(state, resource) {
  state.segmentation = resource;
  const present = regionNames(state);
  for (const name of [...state.styles.keys()]) if (!present.has(name)) state.styles.delete(name);
  state.selected = state.selected.filter((n) => present.has(n));
}
