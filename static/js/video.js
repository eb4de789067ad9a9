/**
 * The video page: upload a clip, scrub its frames, set a style at keyframes on the timeline, preview one
 * painted frame, paint the clip and play the result.
 *
 * Talks to the server only through `api.js`. The result plays in a <video> when the server wrote H.264
 * (`avc1`); an MPEG-4 Part 2 (`mp4v`) file, which browsers do not decode, is played frame by frame from the
 * painted PNG frames instead (and can still be downloaded).
 */

import { createApi } from './api.js';

const POLL_MS = 400;
const VIEW_SIZE = 640;
const PREVIEW_SIZE = 384;

const $ = (id) => document.getElementById(id);

function main() {
  const root = $('video-app');
  const api = createApi(root.dataset.apiRoot);
  const state = { video: null, frame: 0, keys: [], job: null, poll: 0, player: 0, objectUrl: null };
  const el = {
    file: $('video-file'), info: $('video-info'), preset: $('key-preset'), add: $('key-add'),
    preview: $('key-preview'), list: $('key-list'), seed: $('video-seed'), size: $('video-size'),
    paint: $('video-paint'), job: $('video-job'), jobLabel: $('video-job-label'),
    progress: $('video-progress'), cancel: $('video-cancel'), links: $('video-links'),
    view: $('frame-view'), caption: $('frame-caption'), keysBar: $('timeline-keys'),
    scrubber: $('scrubber'), number: $('frame-number'), player: $('player'),
    playerVideo: $('player-video'), playerFrames: $('player-frames'), playerImage: $('player-image'),
    playerPlay: $('player-play'), playerNote: $('player-note'), notice: $('notice-text'),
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

  function showFrame(k) {
    state.frame = k;
    el.scrubber.value = String(k);
    el.number.textContent = `${k} / ${state.video.frames - 1}`;
    showImage(api.videoFrameUrl(state.video.id, k, VIEW_SIZE), `Frame ${k} of the clip`);
    renderKeys();
  }

  function keyframesDoc() {
    if (!state.keys.length) return null;
    return { styles: state.keys.map((k) => ({ frame: k.frame, region: 0, preset: k.preset })) };
  }

  function renderKeys() {
    el.list.replaceChildren();
    el.keysBar.replaceChildren();
    const last = Math.max(1, (state.video?.frames ?? 1) - 1);
    for (const key of state.keys) {
      const item = document.createElement('li');
      const jump = document.createElement('button');
      jump.type = 'button';
      jump.className = 'link-button';
      jump.textContent = `Frame ${key.frame}: ${key.label}`;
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
      marker.title = `Frame ${key.frame}: ${key.label}`;
      marker.setAttribute('aria-label', marker.title);
      marker.setAttribute('aria-current', String(key.frame === state.frame));
      marker.addEventListener('click', () => showFrame(key.frame));
      el.keysBar.append(marker);
    }
  }

  async function loadPresets() {
    try {
      const { presets } = await api.listPresets();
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
    for (const control of [el.scrubber, el.preset, el.add, el.preview, el.paint]) control.disabled = false;
    state.keys = [];
    say('Clip ready: add keyframes, preview a frame, then paint.', 'success');
    showFrame(0);
  });

  el.scrubber.addEventListener('input', () => showFrame(Number(el.scrubber.value)));

  el.add.addEventListener('click', () => {
    const option = el.preset.selectedOptions[0];
    state.keys = state.keys.filter((k) => k.frame !== state.frame);
    state.keys.push({ frame: state.frame, preset: option.value, label: option.textContent });
    state.keys.sort((a, b) => a.frame - b.frame);
    renderKeys();
  });

  el.preview.addEventListener('click', async () => {
    el.preview.disabled = true;
    say(`Painting frame ${state.frame}…`);
    try {
      const { blob } = await api.previewVideoFrame(state.video.id, {
        frame: state.frame, preset: state.keys[0]?.preset ?? el.preset.value,
        keyframes: keyframesDoc(), seed: Number(el.seed.value) || 0, max_size: PREVIEW_SIZE,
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
    if (job.codec === 'avc1') {
      el.playerFrames.hidden = true;
      el.playerVideo.hidden = false;
      el.playerVideo.src = job.links.mp4;
      return;
    }
    el.playerVideo.hidden = true;
    el.playerFrames.hidden = false;
    el.playerNote.textContent = `The MP4 is ${job.codec_name ?? job.codec}, which browsers do not play: `
      + 'shown here frame by frame.';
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
      for (const [label, href] of [['Download MP4', job.links.mp4], ['PNG frames (zip)', job.links.zip]]) {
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
      state.job = await api.createVideoPainting({
        video_id: state.video.id, preset: state.keys[0]?.preset ?? el.preset.value,
        keyframes: keyframesDoc(), seed: Number(el.seed.value) || 0,
        max_size: Number(el.size.value) || VIEW_SIZE,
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

  loadPresets();
}

main();
