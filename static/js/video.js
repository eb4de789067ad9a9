/**
 * The video page: upload a clip, scrub its frames, set at keyframes on the timeline a style, regions drawn
 * on the frame with their own styles and design elements, preview one painted frame, paint the clip and
 * play the result.
 *
 * The regions are drawn with the photo studio's Regions tools (regions/tools.js over a regions/state.js
 * state, the draft drawn by regions/drawing.js) on a canvas over the frame; the element kinds and their
 * patterns are field.js's. The keyframes and the JSON they become are video-keys.js's.
 *
 * Talks to the server only through `api.js`. The result plays in a <video> from the WebM (VP8) the server
 * writes beside the MP4, or from the MP4 when it is H.264 (`avc1`); a painting that has only an MPEG-4
 * Part 2 (`mp4v`) MP4, which browsers do not decode, is played frame by frame from its PNG frames.
 */

import { createApi } from './api.js';
import { KINDS, patternAngle } from './field.js';
import { createPictures, regionsLayer } from './regions/drawing.js';
import { createState } from './regions/state.js';
import { createTools, TOOLS } from './regions/tools.js';
import { describeKey, keyframesDocument, regionShapes } from './video-keys.js';

const POLL_MS = 400;
const VIEW_SIZE = 640;
const PREVIEW_SIZE = 384;
const DRAW_TOOLS = ['select', 'polygon', 'lasso', 'brush'];
const REGION_COLORS = ['#4dabf7', '#69db7c', '#ffd43b', '#da77f2', '#ff6b6b', '#ffa94d', '#3bc9db', '#f783ac'];

const $ = (id) => document.getElementById(id);

function main() {
  const root = $('video-app');
  const api = createApi(root.dataset.apiRoot);
  const state = {
    video: null, frame: 0, keys: [], job: null, poll: 0, player: 0, objectUrl: null, presets: [],
    placing: false,
  };
  const el = {
    file: $('video-file'), info: $('video-info'), preset: $('key-preset'), add: $('key-add'),
    preview: $('key-preview'), list: $('key-list'), seed: $('video-seed'), size: $('video-size'),
    paint: $('video-paint'), job: $('video-job'), jobLabel: $('video-job-label'),
    progress: $('video-progress'), cancel: $('video-cancel'), links: $('video-links'),
    view: $('frame-view'), caption: $('frame-caption'), keysBar: $('timeline-keys'),
    scrubber: $('scrubber'), number: $('frame-number'), player: $('player'),
    playerVideo: $('player-video'), playerFrames: $('player-frames'), playerImage: $('player-image'),
    playerPlay: $('player-play'), playerNote: $('player-note'), notice: $('notice-text'),
    overlay: $('frame-overlay'), regionsPart: $('key-regions'), regionTools: $('region-tools'),
    brush: $('region-brush'), brushOut: $('region-brush-out'), toolHelp: $('region-tool-help'),
    regionList: $('region-list'), elementsPart: $('key-elements'), kind: $('element-kind'),
    angle: $('element-angle'), radius: $('element-radius'), place: $('element-place'),
    elementList: $('element-list'),
  };

  function say(message, kind = 'info') {
    el.notice.textContent = message;
    el.notice.parentElement.dataset.kind = kind;
  }

  function showImage(src, caption) {
    if (state.objectUrl && src !== state.objectUrl) {
      URL.revokeObjectURL(state.objectUrl);
      state.objectUrl = null;
    }
    el.view.src = src;
    el.view.hidden = false;
    el.caption.textContent = caption;
  }

  // ---- the keyframe at the current frame
  const keyAt = (k) => state.keys.find((key) => key.frame === k) ?? null;

  function presetLabel(name) {
    return state.presets.find((p) => p.name === name)?.label ?? name;
  }

  /** The keyframe at the current frame, made (with the chosen style) when there is none. */
  function ensureKey() {
    let key = keyAt(state.frame);
    if (!key) {
      key = { frame: state.frame, preset: el.preset.value, label: presetLabel(el.preset.value),
        shapes: [], styles: {}, elements: [] };
      state.keys.push(key);
      state.keys.sort((a, b) => a.frame - b.frame);
    }
    return key;
  }

  // ---- the drawing canvas over the frame: region shapes, elements, the shape being drawn
  const regions = createState();
  regions.mode = null;
  const pictures = createPictures();
  const layer = regionsLayer(regions, pictures, () => Number(el.brush.value));
  let gesture = null;

  function sourcePoint(event) {
    const rect = el.overlay.getBoundingClientRect();
    return {
      x: ((event.clientX - rect.left) * state.video.width) / rect.width,
      y: ((event.clientY - rect.top) * state.video.height) / rect.height,
    };
  }

  function tracePath(ctx, points, closed) {
    ctx.beginPath();
    points.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    if (closed) ctx.closePath();
  }

  function drawRegions(ctx, key, px) {
    regionShapes(key).forEach((shape, i) => {
      const color = REGION_COLORS[i % REGION_COLORS.length];
      ctx.globalAlpha = 0.45;
      if (shape.type === 'brush') {
        ctx.lineCap = 'round';
        ctx.lineJoin = 'round';
        ctx.lineWidth = 2 * shape.radius;
        ctx.strokeStyle = color;
        tracePath(ctx, shape.points.length === 1 ? [shape.points[0], shape.points[0]] : shape.points, false);
        ctx.stroke();
      } else {
        ctx.fillStyle = color;
        tracePath(ctx, shape.points, true);
        ctx.fill();
        ctx.globalAlpha = 1;
        ctx.lineWidth = 1.5 * px;
        ctx.strokeStyle = color;
        ctx.stroke();
      }
      ctx.globalAlpha = 1;
    });
  }

  function drawElements(ctx, key, px) {
    for (const e of key.elements) {
      const rotation = (e.rotation * Math.PI) / 180;
      ctx.lineWidth = 1.5 * px;
      ctx.strokeStyle = '#fff';
      ctx.beginPath();
      ctx.arc(e.x, e.y, e.radius, 0, Math.PI * 2);
      ctx.setLineDash([4 * px, 4 * px]);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.strokeStyle = '#ffd43b';
      const step = e.radius / 2;
      for (let i = -2; i <= 2; i += 1) {
        for (let j = -2; j <= 2; j += 1) {
          const dx = i * step * 0.8;
          const dy = j * step * 0.8;
          if (e.kind !== 'regular' && i === 0 && j === 0) continue;
          const t = patternAngle(e.kind, dx, dy, rotation);
          const len = step * 0.3;
          ctx.beginPath();
          ctx.moveTo(e.x + dx - Math.cos(t) * len, e.y + dy - Math.sin(t) * len);
          ctx.lineTo(e.x + dx + Math.cos(t) * len, e.y + dy + Math.sin(t) * len);
          ctx.stroke();
        }
      }
      ctx.beginPath();
      ctx.arc(e.x, e.y, 3 * px, 0, Math.PI * 2);
      ctx.fillStyle = '#d9480f';
      ctx.fill();
    }
  }

  function redraw() {
    const canvas = el.overlay;
    const ctx = canvas.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    const width = Math.round(canvas.clientWidth * dpr);
    const height = Math.round(canvas.clientHeight * dpr);
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!state.video || !canvas.clientWidth) return;
    const scale = canvas.clientWidth / state.video.width;
    ctx.setTransform(dpr * scale, 0, 0, dpr * scale, 0, 0);
    const key = keyAt(state.frame);
    if (key) {
      drawRegions(ctx, key, 1 / scale);
      drawElements(ctx, key, 1 / scale);
    }
    layer(ctx, { scale, image: state.video });
  }

  const overlayApi = {
    redraw,
    pixelSize: () => (state.video ? state.video.width / Math.max(1, el.overlay.clientWidth) : 1),
  };
  const toolButtons = new Map();
  for (const name of DRAW_TOOLS) {
    const button = document.createElement('button');
    button.type = 'button';
    button.className = 'button button-ghost';
    button.dataset.tool = name;
    button.textContent = name === 'select' ? 'No tool' : TOOLS.find((t) => t.name === name).label;
    button.setAttribute('aria-pressed', 'false');
    el.regionTools.append(button);
    toolButtons.set(name, button);
  }
  function updateDrawing() {
    el.overlay.classList.toggle('drawing', regions.tool !== 'select' || state.placing);
  }
  const tools = createTools(regions, {
    overlay: overlayApi, stage: el.overlay, notice: { info: (m) => say(m) },
    ui: { toolButtons, toolHelp: el.toolHelp, brushSize: el.brush },
    addShape(shape) {
      const key = ensureKey();
      key.shapes.push(shape);
      key.styles[shape.name] = key.preset;
      regions.shapes = key.shapes;
      renderKeys();
    },
    select: () => {},
    onToolChange(name) {
      if (name !== 'select' && state.placing) setPlacing(false);
      if (name === 'select') el.toolHelp.textContent = 'Choose Polygon, Lasso or Brush to draw a region on the frame.';
      updateDrawing();
    },
  });
  for (const [name, button] of toolButtons) button.addEventListener('click', () => tools.setTool(name));

  function setPlacing(on) {
    state.placing = on;
    el.place.setAttribute('aria-pressed', String(on));
    if (on && regions.tool !== 'select') tools.setTool('select');
    updateDrawing();
  }
  el.place.addEventListener('click', () => setPlacing(!state.placing));

  el.overlay.addEventListener('pointerdown', (event) => {
    if (!state.video) return;
    const point = sourcePoint(event);
    if (state.placing) {
      const key = ensureKey();
      key.elements.push({
        kind: el.kind.value, x: Math.round(point.x * 10) / 10, y: Math.round(point.y * 10) / 10,
        rotation: Number(el.angle.value) || 0, radius: Math.max(1, Number(el.radius.value) || 40),
      });
      renderKeys();
      event.preventDefault();
      return;
    }
    if (tools.pointerHandler.down(point, event)) {
      gesture = event.pointerId;
      el.overlay.setPointerCapture(event.pointerId);
      el.overlay.focus();
      event.preventDefault();
      redraw();
    }
  });
  el.overlay.addEventListener('pointermove', (event) => {
    if (!state.video) return;
    const point = sourcePoint(event);
    tools.pointerHandler.cursor(point);
    if (gesture === event.pointerId) {
      tools.pointerHandler.move(point, event);
      redraw();
    }
  });
  for (const [type, cancelled] of [['pointerup', false], ['pointercancel', true]]) {
    el.overlay.addEventListener(type, (event) => {
      if (gesture !== event.pointerId) return;
      gesture = null;
      tools.pointerHandler.up(sourcePoint(event), event, { cancelled });
      redraw();
    });
  }
  el.overlay.addEventListener('pointerleave', () => {
    regions.hover = null;
    redraw();
  });
  el.overlay.addEventListener('keydown', tools.keydown);
  el.brush.addEventListener('input', () => {
    el.brushOut.textContent = `${el.brush.value} px`;
  });
  el.view.addEventListener('load', redraw);
  window.addEventListener('resize', redraw);
  for (const { kind, label } of KINDS) {
    const option = document.createElement('option');
    option.value = kind;
    option.textContent = label;
    el.kind.append(option);
  }

  function presetSelect(value, labelText, onChange) {
    const select = document.createElement('select');
    select.setAttribute('aria-label', labelText);
    for (const p of state.presets) {
      const option = document.createElement('option');
      option.value = p.name;
      option.textContent = p.label ?? p.name;
      select.append(option);
    }
    select.value = value;
    select.addEventListener('change', () => onChange(select.value));
    return select;
  }

  function removeButton(label, onClick) {
    const remove = document.createElement('button');
    remove.type = 'button';
    remove.className = 'icon-button';
    remove.textContent = '×';
    remove.setAttribute('aria-label', label);
    remove.addEventListener('click', onClick);
    return remove;
  }

  /** The regions and elements of the keyframe at the current frame. */
  function renderParts() {
    const key = keyAt(state.frame);
    el.regionList.replaceChildren();
    el.elementList.replaceChildren();
    regions.shapes = key ? key.shapes : [];
    if (!key) return;
    regionShapes(key).forEach((shape, i) => {
      const item = document.createElement('li');
      const name = document.createElement('span');
      name.textContent = `${shape.name} (id ${i + 1})`;
      name.style.borderLeft = `0.6rem solid ${REGION_COLORS[i % REGION_COLORS.length]}`;
      name.style.paddingLeft = '.3rem';
      const select = presetSelect(key.styles[shape.name] ?? key.preset, `Style of ${shape.name}`, (v) => {
        key.styles[shape.name] = v;
      });
      item.append(name, select, removeButton(`Remove ${shape.name}`, () => {
        key.shapes = key.shapes.filter((s) => s !== shape);
        delete key.styles[shape.name];
        renderKeys();
      }));
      el.regionList.append(item);
    });
    key.elements.forEach((e, i) => {
      const item = document.createElement('li');
      const text = document.createElement('span');
      text.textContent = `${KINDS.find((k) => k.kind === e.kind)?.label ?? e.kind} at `
        + `(${Math.round(e.x)}, ${Math.round(e.y)}), ${e.rotation}°, radius ${e.radius}`;
      item.append(text, removeButton(`Remove element ${i + 1}`, () => {
        key.elements = key.elements.filter((x) => x !== e);
        renderKeys();
      }));
      el.elementList.append(item);
    });
  }

  function showFrame(k) {
    if (k !== state.frame) regions.draft = null;
    state.frame = k;
    el.scrubber.value = String(k);
    el.number.textContent = `${k} / ${state.video.frames - 1}`;
    showImage(api.videoFrameUrl(state.video.id, k, VIEW_SIZE), `Frame ${k} of the clip`);
    renderKeys();
  }

  const keyframesDoc = (maxSize) => keyframesDocument(state.keys, state.video, maxSize);

  function renderKeys() {
    el.list.replaceChildren();
    el.keysBar.replaceChildren();
    const last = Math.max(1, (state.video?.frames ?? 1) - 1);
    for (const key of state.keys) {
      const item = document.createElement('li');
      const jump = document.createElement('button');
      jump.type = 'button';
      jump.className = 'link-button';
      jump.textContent = `Frame ${key.frame}: ${describeKey(key)}`;
      jump.addEventListener('click', () => showFrame(key.frame));
      const remove = document.createElement('button');
      remove.type = 'button';
      remove.className = 'icon-button';
      remove.textContent = '×';
      remove.setAttribute('aria-label', `Remove the keyframe at frame ${key.frame}`);
      remove.addEventListener('click', () => {
        state.keys = state.keys.filter((k) => k !== key);
        renderKeys();
      });
      item.append(jump, remove);
      el.list.append(item);
      const marker = document.createElement('button');
      marker.type = 'button';
      marker.style.left = `${(100 * key.frame) / last}%`;
      marker.title = `Frame ${key.frame}: ${describeKey(key)}`;
      marker.setAttribute('aria-label', marker.title);
      marker.setAttribute('aria-current', String(key.frame === state.frame));
      marker.addEventListener('click', () => showFrame(key.frame));
      el.keysBar.append(marker);
    }
    renderParts();
    redraw();
  }

  async function loadPresets() {
    try {
      const { presets } = await api.listPresets();
      state.presets = presets.map((p) => ({ name: p.name, label: p.label ?? p.name }));
      for (const p of presets) {
        const option = document.createElement('option');
        option.value = p.name;
        option.textContent = p.label ?? p.name;
        el.preset.append(option);
      }
    } catch (err) {
      say(err.message, 'error');
    }
  }

  el.file.addEventListener('change', async () => {
    const file = el.file.files?.[0];
    if (!file) return;
    say(`Uploading ${file.name}…`);
    try {
      state.video = await api.uploadVideo(file);
    } catch (err) {
      say(err.message, 'error');
      return;
    }
    const v = state.video;
    el.info.textContent = `${v.width} × ${v.height}, ${v.frames} frames at ${v.fps} fps (${v.duration} s)`;
    el.scrubber.max = String(v.frames - 1);
    for (const control of [el.scrubber, el.preset, el.add, el.preview, el.paint, el.regionsPart,
      el.elementsPart]) control.disabled = false;
    state.keys = [];
    regions.image = { id: v.id, width: v.width, height: v.height };
    tools.setTool('select');
    setPlacing(false);
    say('Clip ready: add keyframes, draw regions and place elements, preview a frame, then paint.', 'success');
    showFrame(0);
  });

  el.scrubber.addEventListener('input', () => showFrame(Number(el.scrubber.value)));

  el.add.addEventListener('click', () => {
    const option = el.preset.selectedOptions[0];
    const key = ensureKey();
    key.preset = option.value;
    key.label = option.textContent;
    renderKeys();
  });

  el.preview.addEventListener('click', async () => {
    el.preview.disabled = true;
    say(`Painting frame ${state.frame}…`);
    try {
      const { blob } = await api.previewVideoFrame(state.video.id, {
        frame: state.frame, preset: state.keys[0]?.preset ?? el.preset.value,
        keyframes: keyframesDoc(PREVIEW_SIZE), seed: Number(el.seed.value) || 0, max_size: PREVIEW_SIZE,
      });
      const url = URL.createObjectURL(blob);
      showImage(url, `Frame ${state.frame} painted (a preview, painted as an image)`);
      state.objectUrl = url;
      say('Preview ready.', 'success');
    } catch (err) {
      say(err.message, 'error');
    } finally {
      el.preview.disabled = false;
    }
  });

  function stopPlayer() {
    window.clearInterval(state.player);
    state.player = 0;
  }

  function play(job) {
    el.player.hidden = false;
    stopPlayer();
    // The WebM (VP8) plays in every browser; an H.264 MP4 too. An MPEG-4 Part 2 MP4 alone
    // (a painting made before WebMs were written) is stepped through frame by frame.
    const src = job.webm_codec ? job.links.webm : (job.codec === 'avc1' ? job.links.mp4 : null);
    if (src) {
      el.playerFrames.hidden = true;
      el.playerVideo.hidden = false;
      el.playerVideo.onerror = () => playFrames(job, 'The browser could not play the video');
      el.playerVideo.src = src;
      return;
    }
    playFrames(job, `The MP4 is ${job.codec_name ?? job.codec}, which browsers do not play`);
  }

  function playFrames(job, why) {
    stopPlayer();
    el.playerVideo.hidden = true;
    el.playerFrames.hidden = false;
    el.playerNote.textContent = `${why}: shown here frame by frame.`;
    let k = 0;
    const fps = Math.min(30, state.video.fps || 12);
    const step = () => {
      el.playerImage.src = api.videoPaintingFrameUrl(job.id, k);
      k = (k + 1) % job.frames;
    };
    step();
    state.player = window.setInterval(step, 1000 / fps);
    el.playerPlay.textContent = 'Pause';
    el.playerPlay.onclick = () => {
      if (state.player) {
        stopPlayer();
        el.playerPlay.textContent = 'Play';
      } else {
        state.player = window.setInterval(step, 1000 / fps);
        el.playerPlay.textContent = 'Pause';
      }
    };
  }

  async function poll() {
    const job = await api.getVideoPainting(state.job.id).catch((err) => {
      say(err.message, 'error');
      return null;
    });
    if (!job) return;
    state.job = job;
    el.progress.value = Math.round(100 * job.progress);
    const planned = job.frames_planned ?? job.frames;
    const chunks = job.chunks > 1 ? ` in ${job.chunks} chunks` : '';
    el.jobLabel.textContent = job.status === 'running'
      ? `Painting${chunks}: ${job.frames_done} of ${planned} frames` : job.status;
    if (job.frames_done > 0 && job.status === 'running' && job.chunks === 1) {
      showImage(api.videoPaintingFrameUrl(job.id, job.frames_done - 1),
        `Painted frame ${job.frames_done - 1}`);
    }
    if (job.status === 'done') {
      el.job.hidden = true;
      el.paint.disabled = false;
      el.links.innerHTML = '';
      const files = [['Download MP4', job.links.mp4], ['PNG frames (zip)', job.links.zip]];
      if (job.webm_codec) files.splice(1, 0, ['Download WebM', job.links.webm]);
      for (const [label, href] of files) {
        const a = document.createElement('a');
        a.href = href;
        a.textContent = label;
        a.download = '';
        el.links.append(a, ' ');
      }
      say(`Painted ${job.frames} frames (${job.codec_name ?? job.codec}).`, 'success');
      play(job);
      return;
    }
    if (job.status === 'failed' || job.status === 'cancelled') {
      el.job.hidden = true;
      el.paint.disabled = false;
      say(job.error?.message ?? `The painting was ${job.status}.`, job.status === 'failed' ? 'error' : 'info');
      return;
    }
    state.poll = window.setTimeout(poll, POLL_MS);
  }

  el.paint.addEventListener('click', async () => {
    el.paint.disabled = true;
    stopPlayer();
    el.player.hidden = true;
    try {
      const maxSize = Number(el.size.value) || VIEW_SIZE;
      state.job = await api.createVideoPainting({
        video_id: state.video.id, preset: state.keys[0]?.preset ?? el.preset.value,
        keyframes: keyframesDoc(maxSize), seed: Number(el.seed.value) || 0, max_size: maxSize,
      });
    } catch (err) {
      el.paint.disabled = false;
      say(err.message, 'error');
      return;
    }
    el.job.hidden = false;
    el.progress.value = 0;
    el.jobLabel.textContent = 'Queued';
    say('Painting the clip…');
    poll();
  });

  el.cancel.addEventListener('click', async () => {
    if (!state.job) return;
    window.clearTimeout(state.poll);
    try {
      await api.deleteVideoPainting(state.job.id);
    } catch (err) {
      say(err.message, 'error');
    }
    poll();
  });

  tools.setTool('select');
  loadPresets();
}

main();
