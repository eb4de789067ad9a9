/**
 * The painting options outside the style: seed (with a dice for a random one), max size, stroke order and
 * lighting on or off. Stroke order and lighting are options a painter takes or not (its registry
 * `options`); for a painter that does not, the control is disabled and its help says so.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

/** The server takes seeds in [0, 2^53 - 1]; the dice picks 32-bit ones. */
export const MAX_SEED = Number.MAX_SAFE_INTEGER;
export const MAX_SIZE_RANGE = { min: 16, max: 4096 };

/** A random seed from the browser's cryptographic generator. */
export function randomSeed() {
  return window.crypto.getRandomValues(new Uint32Array(1))[0];
}

/**
 * @param {{seed: HTMLInputElement, dice: HTMLButtonElement, maxSize: HTMLInputElement,
 *          ordering: HTMLSelectElement, lighting: HTMLInputElement, lightingState: HTMLElement}} inputs
 * @param {{onLightingChange?: (on: boolean) => void}} [options]
 */
export function createOptions(inputs, { onLightingChange = () => {} } = {}) {
  const { seed, dice, maxSize, ordering, lighting, lightingState } = inputs;
  // The help under each painter option, and its own text for painters that take it.
  const helps = Object.fromEntries(Object.entries({ ordering, lighting }).map(([name, input]) => {
    const help = document.getElementById(input.getAttribute('aria-describedby') ?? '');
    return [name, { input, help, text: help?.textContent ?? '' }];
  }));
  const UNUSED = { ordering: 'does not use a stroke order', lighting: 'does not light its paint' };

  function showLighting() {
    lightingState.textContent = lighting.checked ? 'On' : 'Off';
    onLightingChange(lighting.checked);
  }

  const invalid = (input, message) => {
    input.setAttribute('aria-invalid', 'true');
    return { ok: false, input, message };
  };

  const remove = combine([
    listen(dice, 'click', () => {
      seed.value = String(randomSeed());
      seed.removeAttribute('aria-invalid');
    }),
    listen(lighting, 'change', showLighting),
    ...[seed, maxSize, ordering, lighting].map((input) => listen(input, 'input',
      () => input.removeAttribute('aria-invalid'))),
  ]);

  showLighting();

  return {
    /**
     * Read and check the options.
     *
     * @returns {{ok: true, values: {seed?: number, max_size: number, ordering: string, lighting: boolean}}
     *          | {ok: false, input: HTMLElement, message: string}}
     */
    read() {
      const values = { ordering: ordering.value, lighting: lighting.checked };
      const seedText = seed.value.trim();
      if (seed.validity.badInput) {
        return invalid(seed, `The seed must be a whole number from 0 to ${MAX_SEED}, or empty for a random one.`);
      }
      if (seedText !== '') {
        const value = Number(seedText);
        if (!Number.isInteger(value) || value < 0 || value > MAX_SEED) {
          return invalid(seed, `The seed must be a whole number from 0 to ${MAX_SEED}, or empty for a random one.`);
        }
        values.seed = value;
      }
      const size = Number(maxSize.value.trim());
      if (maxSize.value.trim() === '' || !Number.isInteger(size)
          || size < MAX_SIZE_RANGE.min || size > MAX_SIZE_RANGE.max) {
        return invalid(maxSize,
          `Max size must be a whole number of pixels from ${MAX_SIZE_RANGE.min} to ${MAX_SIZE_RANGE.max}.`);
      }
      values.max_size = size;
      return { ok: true, values };
    },

    /**
     * Enable the stroke order and the lighting switch for a painter that takes them; for one that does
     * not, disable them and say so in their help.
     *
     * @param {{ordering: boolean, lighting: boolean}} used
     * @param {string} painterLabel
     */
    setUsed(used, painterLabel) {
      for (const [name, { input, help, text }] of Object.entries(helps)) {
        const on = Boolean(used[name]);
        input.disabled = !on;
        input.closest('.switch')?.classList.toggle('is-disabled', !on);
        if (help) help.textContent = on ? text : `${painterLabel} ${UNUSED[name]}.`;
      }
    },

    /**
     * Point at an option the server refused (its error's "field"): mark it and focus it.
     *
     * @param {string} field "seed", "max_size", "ordering" or "lighting"
     * @returns {boolean} false when the field is not one of these
     */
    flag(field) {
      const input = { seed, max_size: maxSize, ordering, lighting }[field];
      if (!input) return false;
      input.setAttribute('aria-invalid', 'true');
      input.focus();
      return true;
    },

    /**
     * Show the options an earlier painting was made with.
     *
     * @param {{seed?: number, max_size?: number, ordering?: string, lighting?: boolean}} params
     */
    setValues(params) {
      if (Number.isInteger(params.seed)) seed.value = String(params.seed);
      if (Number.isInteger(params.max_size)) maxSize.value = String(params.max_size);
      if (typeof params.ordering === 'string') {
        if (![...ordering.options].some((option) => option.value === params.ordering)) {
          ordering.append(el('option', { value: params.ordering, textContent: params.ordering }));
        }
        ordering.value = params.ordering;
      }
      if (typeof params.lighting === 'boolean') lighting.checked = params.lighting;
      for (const input of [seed, maxSize, ordering, lighting]) input.removeAttribute('aria-invalid');
      showLighting();
    },

    destroy: remove,
  };
}
