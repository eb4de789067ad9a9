/**
 * A painter's parameters as labelled controls, grouped by their `group`.
 *
 * Built from a painter's `parameters` as GET /api/v1/painters describes them (name, group, label, help,
 * min, max, integer, unit, choices, scale, default); nothing here knows a parameter by name. A parameter
 * with `choices` is a select of its named values (it is sent as the integer `min + index`); any other is a
 * slider with an exact number input beside it, in integer steps for `integer`, logarithmic along the
 * slider for `scale: "log"` (a size from 1 to 256 px spends as much of the slider on 1-16 as on 16-256),
 * with its `unit` shown and its `help` under it and as its tooltip. A range starting at 0 is logarithmic in
 * `value + offset` (`logOffset`: 1 for integers, a thousandth of the range for reals), so a length from 0 to
 * 256 points still spends half the slider below 16. The plain `label` is the name (and the control's
 * accessible name); the paper's `notation` (d_w, f_c) follows it as a hint with a tooltip. Parameters of `level: "advanced"` are folded into an "Advanced" section of
 * their group, closed until opened (or until one of them is refused). Data first: `values` holds the numbers
 * and the inputs only show them. Only values that differ from the base (the preset's, or the painter's
 * defaults) are handed out by `overrides()`, as the painting request's "style" or "params".
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';

/** Known groups in display order; any other group the server sends follows them. */
const GROUP_TITLES = { strokes: 'Strokes', colour: 'Colour', layers: 'Layers', lighting: 'Lighting' };
/**
 * Groups shown open; a painter with none of them has its first group open, and one with few parameters
 * (at most FEW_PARAMETERS) has them all open.
 */
const OPEN_GROUPS = new Set(['strokes']);
const FEW_PARAMETERS = 12;
/** Positions of a logarithmic slider from its minimum to its maximum. */
export const LOG_POSITIONS = 500;

/**
 * What a logarithmic slider adds to a range that starts at or below 0 before taking the logarithm: 1 for
 * integers (counts, lengths in points), a thousandth of the range for reals; 0 for a positive range.
 */
export function logOffset(param) {
  if (param.min > 0) return 0;
  return param.integer ? 1 : (param.max - param.min) / 1000;
}

/** The shifted value whose logarithm the slider follows (positive over the whole range). */
const logBase = (param, value) => (param.min > 0 ? value : value - param.min + logOffset(param));

/** Whether a parameter's slider is logarithmic. */
export const isLog = (param) => param.scale === 'log' && param.max > param.min;

/** Whether a parameter is one of a few named values. */
export const isChoice = (param) => Array.isArray(param.choices) && param.choices.length > 0;

/** Slider step: 1 for integers, otherwise about a hundredth to a thousandth of the range. */
export function stepFor(param) {
  if (param.integer) return 1;
  const span = param.max - param.min;
  return 10 ** (Math.floor(Math.log10(span)) - 2);
}

function decimalsOf(step) {
  return Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
}

/**
 * Round to the parameter's own precision so the numbers sent are the numbers shown: integers, three
 * significant digits along a logarithmic slider, otherwise the slider's step.
 */
export function roundValue(param, value) {
  if (param.integer) return Math.round(value);
  if (isLog(param) && value > 0) {
    const factor = 10 ** (2 - Math.floor(Math.log10(value)));
    return Math.round(value * factor) / factor;
  }
  const factor = 10 ** decimalsOf(stepFor(param));
  return Math.round(value * factor) / factor;
}

/** The slider position (0 .. LOG_POSITIONS) of a value of a logarithmic parameter. */
export function logPosition(param, value) {
  const clamped = Math.min(param.max, Math.max(param.min, value));
  const lo = logBase(param, param.min);
  return Math.round((LOG_POSITIONS * Math.log(logBase(param, clamped) / lo))
    / Math.log(logBase(param, param.max) / lo));
}

/** The value at a position of a logarithmic parameter's slider. */
export function logValue(param, position) {
  const lo = logBase(param, param.min);
  const shifted = lo * (logBase(param, param.max) / lo) ** (position / LOG_POSITIONS);
  const value = param.min > 0 ? shifted : shifted + param.min - logOffset(param);
  return Math.min(param.max, Math.max(param.min, value));
}

function sameValue(a, b) {
  return Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a), Math.abs(b));
}

function formatValue(param, value) {
  if (isChoice(param)) return param.choices[Math.round(value) - param.min] ?? String(value);
  const text = param.integer ? String(Math.round(value)) : String(Math.round(value * 1e6) / 1e6);
  return param.unit ? `${text} ${param.unit}` : text;
}

/** A value as the server may give it (a number, or the name of a choice) as a number, or undefined. */
function numberOf(param, value) {
  if (typeof value === 'number' && Number.isFinite(value)) return value;
  if (typeof value === 'string' && isChoice(param)) {
    const index = param.choices.indexOf(value);
    if (index >= 0) return param.min + index;
  }
  return undefined;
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
  // name -> {param, range (the slider, or the select of a choice), number (null for a choice), reset, row,
  // message, log (whether the slider is logarithmic)}
  const rows = new Map();
  const groups = new Map(); // group -> {details, fieldset, count, advanced (a details, or null), advancedCount}
  const removers = [];

  const order = [...Object.keys(GROUP_TITLES), ...new Set(parameters.map((p) => p.group))]
    .filter((group, i, all) => all.indexOf(group) === i && parameters.some((p) => p.group === group));

  const anyOpen = order.some((group) => OPEN_GROUPS.has(group));
  for (const group of order) {
    const open = parameters.length <= FEW_PARAMETERS || OPEN_GROUPS.has(group) || (!anyOpen && group === order[0]);
    const count = el('span', { className: 'group-count' });
    const fieldset = el('fieldset', { className: 'param-fieldset' }, [
      el('legend', { className: 'visually-hidden', textContent: titleOf(group) }),
    ]);
    const details = el('details', { className: 'param-group', dataset: { group }, open }, [
      el('summary', {}, [el('span', { textContent: titleOf(group) }), count]),
      fieldset,
    ]);
    const members = parameters.filter((p) => p.group === group);
    let advanced = null;
    let advancedCount = null;
    if (members.some((p) => p.level === 'advanced')) {
      advancedCount = el('span', { className: 'group-count' });
      advanced = el('details', { className: 'param-advanced', dataset: { group } }, [
        el('summary', {}, [el('span', { textContent: 'Advanced' }), advancedCount]),
      ]);
    }
    groups.set(group, { details, fieldset, count, advanced, advancedCount });
  }
  container.replaceChildren(...[...groups.values()].map((g) => g.details));

  for (const param of parameters) {
    const id = `param-${param.name}`;
    const helpId = `${id}-help`;
    const choice = isChoice(param);
    const log = !choice && isLog(param);
    const step = stepFor(param);
    // The one input that moves the value: a select of the named values, or the slider.
    const range = choice
      ? el('select', { id, 'aria-describedby': helpId },
        param.choices.map((name, i) => el('option', { value: String(param.min + i), textContent: name })))
      : el('input', {
        type: 'range', id, 'aria-describedby': helpId,
        ...(log ? { min: 0, max: LOG_POSITIONS, step: 1, dataset: { scale: 'log' } }
          : { min: param.min, max: param.max, step }),
      });
    const number = choice ? null : el('input', {
      type: 'number', className: 'param-number', min: param.min, max: param.max, step,
      inputmode: param.integer ? 'numeric' : 'decimal', 'aria-label': `${param.label}, exact value`,
      'aria-describedby': helpId,
    });
    const reset = el('button', {
      type: 'button', className: 'param-reset', 'aria-label': `Reset ${param.label} to the preset's value`,
      title: 'Back to the preset\'s value', textContent: '↺',
    });
    const message = el('span', { className: 'param-message', role: 'alert' });
    const row = el('div', {
      className: `param${choice ? ' param-choice' : ''}`, dataset: { name: param.name },
    }, [
      el('div', { className: 'param-head' }, [
        el('span', { className: 'param-name' }, [
          el('label', { for: id, textContent: param.label, title: param.help }),
          // The paper's symbol is a hint beside the name, not part of the control's accessible name.
          param.notation ? el('span', {
            className: 'notation', title: `Written ${param.notation} in the source paper`,
            textContent: `(${param.notation})`,
          }) : null,
        ]),
        reset,
      ]),
      el('div', { className: 'param-inputs' }, [
        range,
        number ? el('span', { className: 'param-number-wrap' }, [
          number,
          param.unit ? el('span', { className: 'unit', 'aria-hidden': 'true', textContent: param.unit }) : null,
        ]) : null,
      ]),
      el('p', { className: 'help', id: helpId, textContent: param.help }),
      message,
    ]);
    const home = groups.get(param.group);
    if (param.level === 'advanced' && home.advanced) home.advanced.append(row);
    else home.fieldset.append(row);
    rows.set(param.name, { param, range, number, reset, row, message, log });

    if (choice) {
      removers.push(listen(range, 'change', () => set(param.name, Number(range.value))));
    } else {
      removers.push(
        listen(range, 'input', () => {
          if (!log) {
            set(param.name, range.valueAsNumber);
            return;
          }
          const position = range.valueAsNumber;
          let value = roundValue(param, logValue(param, position));
          // A step too small to change an integer still moves it by one, in the slider's direction.
          const before = values[param.name];
          if (sameValue(value, before) && position !== logPosition(param, before)) {
            value = before + (position > logPosition(param, before) ? 1 : -1) * stepFor(param);
          }
          set(param.name, value);
        }),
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
      );
    }
    removers.push(listen(reset, 'click', () => {
      set(param.name, base[param.name]);
      showProblem(param.name, null);
      range.focus(); // the reset button is disabled now and would drop the focus
    }));
  }

  // Each group's advanced section closes it.
  for (const { fieldset, advanced } of groups.values()) if (advanced) fieldset.append(advanced);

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
    const { range, number, message } = rows.get(name);
    const input = number ?? range;
    message.textContent = problem ?? '';
    if (problem) input.setAttribute('aria-invalid', 'true');
    else input.removeAttribute('aria-invalid');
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
    const { param, range, number, reset, row, log } = rows.get(name);
    const value = values[name];
    range.value = String(log ? logPosition(param, value) : value);
    if (number) {
      range.setAttribute('aria-valuetext', formatValue(param, value));
      if (!keepNumber) number.value = String(value);
    }
    const changed = !sameValue(value, base[name]);
    row.classList.toggle('is-changed', changed);
    reset.disabled = !changed;
  }

  function changedNames() {
    return parameters.map((p) => p.name).filter((name) => !sameValue(values[name], base[name]));
  }

  function summarise() {
    const changed = new Set(changedNames());
    for (const [group, { count, advancedCount }] of groups) {
      const n = parameters.filter((p) => p.group === group && changed.has(p.name)).length;
      count.textContent = n ? `${n} changed` : '';
      if (advancedCount) {
        const m = parameters.filter((p) => p.group === group && p.level === 'advanced'
          && changed.has(p.name)).length;
        advancedCount.textContent = m ? `${m} changed` : '';
      }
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
      for (const [name, { param }] of rows) {
        const value = numberOf(param, style[name]);
        if (value !== undefined) base[name] = value;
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
        const number = rows.has(name) ? numberOf(rows.get(name).param, value) : undefined;
        if (number !== undefined) values[name] = number;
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
     * @param {string} name parameter name
     * @param {string} message the server's message
     * @returns {boolean} false when there is no such parameter
     */
    flag(name, message) {
      const entry = rows.get(name);
      if (!entry) return false;
      const home = groups.get(entry.param.group);
      home.details.open = true;
      if (home.advanced && entry.param.level === 'advanced') home.advanced.open = true;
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
