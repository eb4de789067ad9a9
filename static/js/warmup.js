/**
 * The "Warming up the painter…" hint: shown while the server's engine is still compiling or loading its
 * kernels (`GET /healthz` says `"engine": "warming"`), hidden for good once it is ready (or its warm-up
 * failed: paintings then merely start slower). A server without the field counts as ready.
 */

const POLL_MS = 1500;

/**
 * @param {{url: string, hint: HTMLElement}} options
 * @returns {{stop(): void}}
 */
export function watchWarmup({ url, hint }) {
  let timer = 0;
  let stopped = false;

  async function poll() {
    let engine = 'ready';
    try {
      const response = await fetch(url, { cache: 'no-store', credentials: 'same-origin' });
      engine = (await response.json()).engine ?? 'ready';
    } catch {
      engine = hint.hidden ? 'ready' : 'warming'; // a hiccup keeps what is shown
    }
    if (stopped) return;
    hint.hidden = engine !== 'warming';
    if (engine === 'warming') timer = window.setTimeout(poll, POLL_MS);
  }

  poll();
  return {
    stop() {
      stopped = true;
      window.clearTimeout(timer);
    },
  };
}
