/**
 * The chosen preset's parameters as labelled sliders with exact number inputs, grouped by kind.
 *
 * Built from the `parameters` list of GET /api/v1/presets (name, group, label, help, min, max, integer,
 * unit, default). Data first: `values` holds the numbers and the inputs only show them. Only values that
 * differ from the preset's are handed out by `overrides()`, as the painting request's "style".
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

/** Known groups in display order; any other group the server sends follows them. */
const GROUP_TITLES = { strokes: 'Strokes', colour: 'Colour', layers: 'Layers', lighting: 'Lighting' };
const OPEN_GROUPS = new Set(['strokes']);

/** Slider step: 1 for integers, otherwise about a hundredth to a thousandth of the range. */
export function stepFor(param) {
  if (param.integer) return 1;
  const span = param.max - param.min;
  return 10 ** (Math.floor(Math.log10(span)) - 2);
}

function decimalsOf(step) {
  return Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
}

/** Round to the parameter's own precision so the numbers sent are the numbers shown. */
export function roundValue(param, value) {
  if (param.integer) return Math.round(value);
  const factor = 10 ** decimalsOf(stepFor(param));
  return Math.round(value * factor) / factor;
}

function sameValue(a, b) {
  return Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a), Math.abs(b));
}

function formatValue(param, value) {
  const text = param.integer ? String(Math.round(value)) : String(Math.round(value * 1e6) / 1e6);
  return param.unit ? `${text} ${param.unit}` : text;
}

function titleOf(group) {
  return GROUP_TITLES[group] ?? group.charAt(0).toUpperCase() + group.slice(1);
}

/**
 * @param {HTMLElement} container contents are replaced
 * @param {object[]} parameters the server's parameter descriptions
 * @param {{onChange?: (changed: number) => void}} [options] told the number of changed values
 */
export function createParams(container, parameters, { onChange = () => {} } = {}) {
  const base = Object.fromEntries(parameters.map((p) => [p.name, p.default]));
  const values = { ...base };
  const rows = new Map(); // name -> {param, range, number, row, message}
  const groups = new Map(); // group -> {details, fieldset, count}
  const removers = [];

  const order = [...Object.keys(GROUP_TITLES), ...new Set(parameters.map((p) => p.group))]
    .filter((group, i, all) => all.indexOf(group) === i && parameters.some((p) => p.group === group));

  for (const group of order) {
    const count = el('span', { className: 'group-count' });
    const fieldset = el('fieldset', { className: 'param-fieldset' }, [
      el('legend', { className: 'visually-hidden', textContent: titleOf(group) }),
    ]);
    const details = el('details', { className: 'param-group', dataset: { group }, open: OPEN_GROUPS.has(group) }, [
      el('summary', {}, [el('span', { textContent: titleOf(group) }), count]),
      fieldset,
    ]);
    groups.set(group, { details, fieldset, count });
  }
  container.replaceChildren(...[...groups.values()].map((g) => g.details));

  for (const param of parameters) {
    const id = `param-${param.name}`;
    const step = stepFor(param);
    const helpId = `${id}-help`;
    const range = el('input', {
      type: 'range', id, min: param.min, max: param.max, step, 'aria-describedby': helpId,
    });
    const number = el('input', {
      type: 'number', className: 'param-number', min: param.min, max: param.max, step,
      inputmode: param.integer ? 'numeric' : 'decimal', 'aria-label': `${param.label}, exact value`,
      'aria-describedby': helpId,
    });
    const reset = el('button', {
      type: 'button', className: 'param-reset', 'aria-label': `Reset ${param.label} to the preset's value`,
      title: 'Back to the preset\'s value', textContent: '↺',
    });
    const message = el('span', { className: 'param-message', role: 'alert' });
    const row = el('div', { className: 'param', dataset: { name: param.name } }, [
      el('div', { className: 'param-head' }, [
        el('label', { for: id, textContent: param.label }),
        reset,
      ]),
      el('div', { className: 'param-inputs' }, [
        range,
        el('span', { className: 'param-number-wrap' }, [
          number,
          param.unit ? el('span', { className: 'unit', 'aria-hidden': 'true', textContent: param.unit }) : null,
        ]),
      ]),
      el('p', { className: 'help', id: helpId, textContent: param.help }),
      message,
    ]);
    groups.get(param.group).fieldset.append(row);
    rows.set(param.name, { param, range, number, reset, row, message });

    removers.push(
      listen(range, 'input', () => set(param.name, range.valueAsNumber)),
      listen(number, 'input', () => {
        const problem = check(param, number.value);
        showProblem(param.name, problem);
        if (!problem) set(param.name, Number(number.value), { typed: true });
      }),
      // On leaving the field, whatever was left typed becomes the value in force again.
      listen(number, 'change', () => {
        showProblem(param.name, null);
        render(param.name);
      }),
      listen(reset, 'click', () => {
        set(param.name, base[param.name]);
        showProblem(param.name, null);
        range.focus(); // the reset button is disabled now and would drop the focus
      }),
    );
  }

  function check(param, text) {
    if (text.trim() === '') return `${param.label} needs a value.`;
    const value = Number(text);
    if (!Number.isFinite(value)) return `${param.label} must be a number.`;
    if (param.integer && !Number.isInteger(value)) return `${param.label} must be a whole number.`;
    if (value < param.min || value > param.max) {
      return `${param.label} must lie between ${param.min} and ${param.max}.`;
    }
    return null;
  }

  function showProblem(name, problem) {
    const { number, message } = rows.get(name);
    message.textContent = problem ?? '';
    if (problem) number.setAttribute('aria-invalid', 'true');
    else number.removeAttribute('aria-invalid');
  }

  /** A typed number is kept as typed (to 6 decimals); a slider position is rounded to the slider's step. */
  function set(name, value, { typed = false } = {}) {
    const { param } = rows.get(name);
    const clamped = Math.min(param.max, Math.max(param.min, value));
    values[name] = typed && !param.integer ? Math.round(clamped * 1e6) / 1e6 : roundValue(param, clamped);
    render(name, { keepNumber: typed });
    summarise();
  }

  function render(name, { keepNumber = false } = {}) {
    const { param, range, number, reset, row } = rows.get(name);
    const value = values[name];
    range.value = String(value);
    range.setAttribute('aria-valuetext', formatValue(param, value));
    if (!keepNumber) number.value = String(value);
    const changed = !sameValue(value, base[name]);
    row.classList.toggle('is-changed', changed);
    reset.disabled = !changed;
  }

  function changedNames() {
    return parameters.map((p) => p.name).filter((name) => !sameValue(values[name], base[name]));
  }

  function summarise() {
    const changed = new Set(changedNames());
    for (const [group, { count }] of groups) {
      const n = parameters.filter((p) => p.group === group && changed.has(p.name)).length;
      count.textContent = n ? `${n} changed` : '';
    }
    onChange(changed.size);
  }

  function renderAll() {
    for (const name of rows.keys()) {
      showProblem(name, null);
      render(name);
    }
    summarise();
  }

  renderAll();

  return {
    /**
     * Take a preset's full style as the new base; every value returns to it.
     *
     * @param {Record<string, number>} style
     */
    setBase(style) {
      for (const name of rows.keys()) {
        if (typeof style[name] === 'number') base[name] = style[name];
        values[name] = base[name];
      }
      renderAll();
    },

    /**
     * Show given values (e.g. the full style of an earlier painting) against the current base.
     *
     * @param {Record<string, number>} style
     */
    setValues(style) {
      for (const [name, value] of Object.entries(style)) {
        if (rows.has(name) && typeof value === 'number') values[name] = value;
      }
      renderAll();
    },

    /** Every value back to the preset's. */
    reset() {
      Object.assign(values, base);
      renderAll();
    },

    /** @returns {Record<string, number>} only the values changed from the preset */
    overrides() {
      return Object.fromEntries(changedNames().map((name) => [name, values[name]]));
    },

    /**
     * Point at a value the server refused: open its group, show the reason by it and focus it.
     *
     * @param {string} name style field name
     * @param {string} message the server's message
     * @returns {boolean} false when there is no such parameter
     */
    flag(name, message) {
      const entry = rows.get(name);
      if (!entry) return false;
      groups.get(entry.param.group).details.open = true;
      showProblem(name, message);
      entry.range.focus();
      return true;
    },

    /** Grey out a whole group (the lighting group while lighting is off). */
    setGroupDisabled(group, disabled) {
      const entry = groups.get(group);
      if (!entry) return;
      entry.fieldset.disabled = disabled;
      entry.details.classList.toggle('is-disabled', disabled);
    },

    destroy: combine(removers),
  };
}
