/**
 * The Painterly HTTP API v1 as plain async functions.
 *
 * Every error the server sends is JSON `{"error": {"code", "message", "field"?}}`; `request` (JSON answers) and
 * `requestBlob` / `fetchBlob` (binary answers: images) turn it (and network failures, and any non-JSON error a
 * proxy may give) into an `ApiError` whose `message` can be shown to a person as it is.
 *
 * Work on a large image (a segmentation, a field preview) may be deferred by the server to a worker: it answers
 * 202 with a work resource (`work_url`), and `request` polls that until it holds the answer, so callers see the
 * same result either way.
 */

/** An API call that did not succeed. `status` is 0 when the server could not be reached. */
export class ApiError extends Error {
  /**
   * @param {number} status HTTP status, or 0 for a network failure
   * @param {string} code snake_case error code from the server, or one chosen here
   * @param {string} message readable sentence
   * @param {string|null} [field] the request field the server blames, e.g. "seed" or "style.opacity"
   */
  constructor(status, code, message, field = null) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.code = code;
    this.field = field;
  }
}

const FALLBACK_MESSAGES = {
  400: 'The request was not understood.',
  404: 'That item no longer exists.',
  409: 'That item is not ready yet.',
  413: 'The file is too large for the server.',
  415: 'That file type is not supported.',
  422: 'The image could not be read.',
  429: 'Too many requests; wait a moment and try again.',
  503: 'The service is unavailable right now; try again shortly.',
};

function fallbackMessage(response) {
  return FALLBACK_MESSAGES[response.status]
    ?? `The server answered ${response.status}${response.statusText ? ` ${response.statusText}` : ''}.`;
}

async function readBody(response) {
  if (response.status === 204) return null;
  const text = await response.text();
  if (!text) return null;
  try {
    return JSON.parse(text);
  } catch {
    return undefined;
  }
}

/** The ApiError for an answer that is not ok, from its parsed body (`readBody`). */
function refusal(response, data) {
  const error = data && typeof data === 'object' ? data.error : undefined;
  const message = error && typeof error.message === 'string' && error.message
    ? error.message : fallbackMessage(response);
  const code = error && typeof error.code === 'string' ? error.code : `http_${response.status}`;
  const field = error && typeof error.field === 'string' ? error.field : null;
  return new ApiError(response.status, code, message, field);
}

/**
 * `fetch` with the session cookie; a network failure becomes an ApiError with status 0 (an abort stays an
 * AbortError).
 *
 * @param {{json?: any, form?: FormData, signal?: AbortSignal, accept?: string, cache?: RequestCache}} options
 */
async function send(method, url, { json, form, signal, accept, cache } = {}) {
  const headers = accept ? { Accept: accept } : {};
  let body;
  if (json !== undefined) {
    headers['Content-Type'] = 'application/json';
    body = JSON.stringify(json);
  } else if (form !== undefined) {
    body = form;
  }
  try {
    return await fetch(url, {
      method, headers, body, signal, cache, credentials: 'same-origin',
    });
  } catch (err) {
    if (err.name === 'AbortError') throw err;
    throw new ApiError(0, 'network_error',
      'The Painterly server cannot be reached. Check that it is running and try again.');
  }
}

/** Status of the ApiError of deferred work that failed, by its error code. */
const WORK_ERROR_STATUS = { not_found: 404, busy: 503, unavailable: 503 };

/** Whether a 202 body is deferred work (GET /api/v1/work/{id}), not an accepted job. */
function isWork(data) {
  return Boolean(data) && typeof data.work_url === 'string'
    && ['queued', 'running', 'done', 'failed'].includes(data.status);
}

function pause(ms, signal) {
  return new Promise((resolve, reject) => {
    if (signal?.aborted) { reject(new DOMException('Aborted', 'AbortError')); return; }
    const timer = setTimeout(resolve, ms);
    signal?.addEventListener('abort', () => {
      clearTimeout(timer);
      reject(new DOMException('Aborted', 'AbortError'));
    }, { once: true });
  });
}

/**
 * Poll deferred work until it is done (its result, as the request would have answered) or failed (its error,
 * thrown). Polls every 250 ms at first, slowing to the server's Retry-After.
 */
async function awaitWork(work, response, signal) {
  let delay = 250;
  for (;;) {
    if (work.status === 'done') return { body: work.result, response };
    if (work.status === 'failed') {
      const error = work.error || {};
      throw new ApiError(WORK_ERROR_STATUS[error.code] ?? 422, error.code || 'failed',
        error.message || 'The server could not do this.', error.field ?? null);
    }
    const retry = Number(response.headers.get('Retry-After')) * 1000 || 1000;
    await pause(Math.min(delay, retry), signal);
    delay *= 2;
    response = await send('GET', work.work_url, { signal, accept: 'application/json', cache: 'no-store' });
    const data = await readBody(response);
    if (!response.ok) throw refusal(response, data);
    if (!isWork(data)) throw new ApiError(response.status, 'bad_response', 'The server sent an unexpected answer.');
    work = data;
  }
}

/** A request whose answer is binary: its Blob, or the ApiError of a refusal. */
async function binary(method, url, { json, signal } = {}) {
  const response = await send(method, url, { json, signal, cache: 'no-store' });
  if (!response.ok) throw refusal(response, await readBody(response));
  return { blob: await response.blob(), response };
}

/**
 * POST a form by XMLHttpRequest, reporting the upload's progress; the answer and its refusals as `request`'s.
 *
 * @param {string} url
 * @param {FormData} form
 * @param {{onProgress: (fraction: number) => void, signal?: AbortSignal}} options
 * @returns {Promise<any>} the parsed JSON body
 */
function uploadWithProgress(url, form, { onProgress, signal }) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open('POST', url);
    xhr.withCredentials = true;
    xhr.setRequestHeader('Accept', 'application/json');
    xhr.upload.addEventListener('progress', (event) => {
      if (event.lengthComputable && event.total > 0) onProgress(Math.min(1, event.loaded / event.total));
    });
    xhr.upload.addEventListener('load', () => onProgress(1));
    xhr.addEventListener('load', () => {
      let data;
      try {
        data = xhr.responseText ? JSON.parse(xhr.responseText) : null;
      } catch {
        data = undefined;
      }
      const answer = { status: xhr.status, statusText: xhr.statusText };
      if (xhr.status < 200 || xhr.status >= 300) reject(refusal(answer, data));
      else if (data === undefined) reject(new ApiError(xhr.status, 'bad_response', 'The server sent an answer that is not JSON.'));
      else resolve(data);
    });
    xhr.addEventListener('error', () => reject(new ApiError(0, 'network_error',
      'The Painterly server cannot be reached. Check that it is running and try again.')));
    xhr.addEventListener('abort', () => reject(new DOMException('The upload was cancelled.', 'AbortError')));
    signal?.addEventListener('abort', () => xhr.abort(), { once: true });
    onProgress(0);
    xhr.send(form);
  });
}

/**
 * Build the API client.
 *
 * @param {string} root base URL of API v1, e.g. "/api/v1"
 */
export function createApi(root) {
  const base = root.replace(/\/+$/, '');

  /**
   * Send one request and return the parsed JSON body (null for an empty body).
   *
   * @param {string} method
   * @param {string} path path below the API root, starting with "/"
   * @param {{json?: any, form?: FormData, signal?: AbortSignal}} [options]
   * @returns {Promise<{body: any, response: Response}>}
   */
  async function request(method, path, { json, form, signal } = {}) {
    const response = await send(method, base + path, { json, form, signal, accept: 'application/json' });
    const data = await readBody(response);
    if (!response.ok) throw refusal(response, data);
    if (data === undefined) {
      throw new ApiError(response.status, 'bad_response', 'The server sent an answer that is not JSON.');
    }
    if (response.status === 202 && isWork(data)) return awaitWork(data, response, signal);
    return { body: data, response };
  }

  /**
   * Send one request whose answer is binary (an image) and return it as a Blob. The browser cache is not
   * used: a segmentation's pictures keep their URL when its shapes change.
   *
   * @param {string} method
   * @param {string} path path below the API root, starting with "/"
   * @param {{json?: any, signal?: AbortSignal}} [options]
   * @returns {Promise<{blob: Blob, response: Response}>} `response` for the answer's headers
   */
  function requestBlob(method, path, options = {}) {
    return binary(method, base + path, options);
  }

  /**
   * GET a link the server sent in a resource (e.g. a segmentation's "overlay_url") as a Blob.
   *
   * @param {string} url
   * @param {{signal?: AbortSignal}} [options]
   * @returns {Promise<{blob: Blob, response: Response}>}
   */
  function fetchBlob(url, { signal } = {}) {
    return binary('GET', url, { signal });
  }

  const id = (value) => encodeURIComponent(value);

  return {
    request,
    requestBlob,
    fetchBlob,

    /** @returns {Promise<{presets: object[], parameters: object[]}>} the layered painter's presets */
    async listPresets() {
      return (await request('GET', '/presets')).body;
    },

    /**
     * The painter registry: every painting algorithm with its parameters, presets and options.
     *
     * @returns {Promise<{painters: object[]}>} an ApiError with status 404 from a server without it
     */
    async listPainters() {
      return (await request('GET', '/painters')).body;
    },

    /**
     * Upload a photo (multipart field "file"). With `onProgress` it is sent by XMLHttpRequest, whose upload
     * events `fetch` does not give: `onProgress(fraction)` for the bytes sent, 1 once they are all sent
     * (the server then checks the photo).
     *
     * @param {File} file
     * @param {{onProgress?: (fraction: number) => void, signal?: AbortSignal}} [options]
     * @returns {Promise<{id: string, width: number, height: number, url: string, content_url: string}>}
     */
    async uploadImage(file, { onProgress, signal } = {}) {
      const form = new FormData();
      form.append('file', file, file.name);
      if (!onProgress) return (await request('POST', '/images', { form, signal })).body;
      return uploadWithProgress(base + '/images', form, { onProgress, signal });
    },

    async getImage(imageId) {
      return (await request('GET', `/images/${id(imageId)}`)).body;
    },

    /**
     * Start a painting job.
     *
     * @param {object} params {image_id, painter?, preset?, params? (style? for the layered painter), seed?,
     *   max_size?, ordering?, lighting?, regions?, elements?, zero_field_regions?}
     * @returns {Promise<object>} the painting resource (status "queued" or later)
     */
    async createPainting(params) {
      return (await request('POST', '/paintings', { json: params })).body;
    },

    /**
     * Paint the settings of a painting request small, now (the studio's instant preview).
     *
     * @param {object} params a createPainting body plus `session` (a newer preview of the same session
     *   supersedes this one) and `size` (longest side in px)
     * @returns {Promise<{blob: Blob, response: Response}>} the PNG; an ApiError "superseded" (409) when a
     *   newer preview of the session was asked for first
     */
    createPreview(params, { signal } = {}) {
      return requestBlob('POST', '/previews', { json: params, signal });
    },

    /**
     * A preset of a painter painted from the photo `imageId`, as a painting of `maxSize` px would look.
     *
     * @returns {Promise<{blob: Blob, response: Response}>}
     */
    photoThumbnail(imageId, painter, preset, maxSize, { signal } = {}) {
      const query = maxSize ? `?max_size=${Number(maxSize)}` : '';
      return binary('GET', `${base}/images/${id(imageId)}/thumbnails/${id(painter)}/${id(preset)}.png${query}`,
        { signal });
    },

    async getPainting(paintingId, { signal } = {}) {
      return (await request('GET', `/paintings/${id(paintingId)}`, { signal })).body;
    },

    /**
     * Cancel a queued or running painting, or delete a finished one.
     *
     * @returns {Promise<{deleted: boolean, painting: object|null}>} `deleted` is true for the 204 answer
     */
    async deletePainting(paintingId) {
      const { body, response } = await request('DELETE', `/paintings/${id(paintingId)}`);
      return { deleted: response.status === 204, painting: body };
    },

    /** @returns {Promise<object[]>} the owner's paintings, newest first */
    async listPaintings() {
      const body = (await request('GET', '/paintings')).body;
      return Array.isArray(body?.paintings) ? body.paintings : [];
    },

    /**
     * Upload a clip (MP4, WebM, MOV, GIF or a zip of frames) as multipart field "file".
     *
     * @param {File|Blob} file
     * @returns {Promise<object>} the video resource: {id, width, height, frames, fps, duration, frame_url, ...}
     */
    async uploadVideo(file) {
      const form = new FormData();
      form.append('file', file, file.name || 'clip.mp4');
      return (await request('POST', '/videos', { form })).body;
    },

    /**
     * GET an export the server may build first (a re-render, a time-lapse, a large SVG): while it answers
     * 202 "building", wait its Retry-After and ask again (at most `maxWait` seconds in all).
     *
     * @param {string} url a link of the painting resource, with its query
     * @param {{signal?: AbortSignal, onBuilding?: (body: object) => void, maxWait?: number}} [options]
     * @returns {Promise<{blob: Blob, filename: string|null}>} `filename` from Content-Disposition
     */
    async fetchExport(url, { signal, onBuilding, maxWait = 600 } = {}) {
      const started = Date.now();
      for (;;) {
        const response = await send('GET', url, { signal, cache: 'no-store' });
        if (response.status === 202) {
          const body = await readBody(response);
          onBuilding?.(body ?? {});
          const wait = Math.max(1, Number(response.headers.get('Retry-After')) || 2);
          if ((Date.now() - started) / 1000 + wait > maxWait) {
            throw new ApiError(504, 'export_timeout', 'The export is taking too long; try again later.');
          }
          await new Promise((resolve, reject) => {
            const timer = setTimeout(resolve, wait * 1000);
            signal?.addEventListener('abort', () => {
              clearTimeout(timer);
              reject(new DOMException('The export was cancelled.', 'AbortError'));
            }, { once: true });
          });
          continue;
        }
        if (!response.ok) throw refusal(response, await readBody(response));
        const disposition = response.headers.get('Content-Disposition') ?? '';
        const match = /filename="([^"]+)"/.exec(disposition);
        return { blob: await response.blob(), filename: match ? match[1] : null };
      }
    },

    /** URL of source frame `index` of a video (for an <img>), at most `maxSize` px on its longest side. */
    videoFrameUrl(videoId, index, maxSize) {
      const query = maxSize ? `?max_size=${Number(maxSize)}` : '';
      return `${base}/videos/${id(videoId)}/frames/${Number(index)}.png${query}`;
    },

    /**
     * One frame painted as an image, in the style the keyframes give it there.
     *
     * @param {string} videoId
     * @param {object} params {frame, preset?, params?, keyframes?, seed?, max_size?}
     * @returns {Promise<{blob: Blob, response: Response}>}
     */
    previewVideoFrame(videoId, params, { signal } = {}) {
      return requestBlob('POST', `/videos/${id(videoId)}/preview`, { json: params, signal });
    },

    /** Start a video painting: {video_id, preset?, params?, keyframes?, options?, seed?, max_size?}. */
    async createVideoPainting(params) {
      return (await request('POST', '/video-paintings', { json: params })).body;
    },

    async getVideoPainting(paintingId, { signal } = {}) {
      return (await request('GET', `/video-paintings/${id(paintingId)}`, { signal })).body;
    },

    /** Cancel a running video painting, or delete a finished one. */
    async deleteVideoPainting(paintingId) {
      const { body, response } = await request('DELETE', `/video-paintings/${id(paintingId)}`);
      return { deleted: response.status === 204, painting: body };
    },

    /** URL of painted frame `index` of a video painting. */
    videoPaintingFrameUrl(paintingId, index) {
      return `${base}/video-paintings/${id(paintingId)}/frames/${Number(index)}.png`;
    },

    /**
     * The salience map and classes of an image under a model (measured once on the server).
     *
     * @returns {Promise<{model: string, classes: object[], width: number, height: number, map_url: string,
     *   classes_url: string}>}
     */
    async getSalience(imageId, model = 'default') {
      return (await request('GET', `/images/${id(imageId)}/salience?model=${id(model)}`)).body;
    },

    /** @returns {Promise<object[]>} the built-in salience models and the owner's */
    async listSalienceModels() {
      const body = (await request('GET', '/salience/models')).body;
      return Array.isArray(body?.models) ? body.models : [];
    },

    /**
     * Train a salience model from label masks.
     *
     * @param {{name: string, classes: string[], examples: {image_id: string, mask: string}[]}} body masks as
     *   PNG data URLs (red channel = label: 1 not salient, 2 + k class k; transparent = unlabelled)
     */
    async createSalienceModel(body) {
      return (await request('POST', '/salience/models', { json: body })).body;
    },

    async deleteSalienceModel(modelId) {
      await request('DELETE', `/salience/models/${id(modelId)}`);
    },

    /**
     * Start the salience painter's genetic search.
     *
     * @param {object} body {image_id, generations, population?, window?, tolerance?, salience_model?, preset?,
     *   params?, seed?, max_size?, lighting?}
     * @returns {Promise<object>} the painting resource with its `salience` progress
     */
    async createSalienceSearch(body) {
      return (await request('POST', '/salience/paintings', { json: body })).body;
    },

    async getSalienceSearch(paintingId, { signal } = {}) {
      return (await request('GET', `/salience/paintings/${id(paintingId)}`, { signal })).body;
    },
  };
}
