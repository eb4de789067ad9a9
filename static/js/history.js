/**
 * The session's earlier paintings (GET /api/v1/paintings, newest first), each with a thumbnail of its PNG;
 * choosing one shows it again, and finished ones can be deleted.
 */

import { el } from './dom.js';
import { listen, combine } from './events.js';
import { describeStatus } from './job.js';

function timeOf(painting) {
  const date = new Date(painting.created_at);
  return Number.isNaN(date.getTime()) ? '' : date.toLocaleTimeString([], { hour: '2-digit', minute: '2-digit' });
}

/**
 * @param {{list: HTMLElement, empty: HTMLElement, refresh: HTMLButtonElement}} view
 * @param {ReturnType<import('./api.js').createApi>} api
 * @param {{labelFor: (painting: object) => string, onSelect: (painting: object) => void,
 *          onDelete: (painting: object) => void, onError: (err: Error) => void}} handlers
 */
export function createHistory(view, api, { labelFor, onSelect, onDelete, onError }) {
  let paintings = [];
  let currentId = null;
  let itemRemovers = () => {};

  function item(painting) {
    const label = labelFor(painting);
    const done = painting.status === 'done';
    const when = timeOf(painting);
    const thumb = done
      ? el('img', { className: 'history-thumb', src: painting.links?.png, alt: '', loading: 'lazy', decoding: 'async' })
      : el('span', {
        className: `history-thumb history-thumb-${painting.status}`, 'aria-hidden': 'true',
        textContent: { failed: '!', cancelled: '–' }[painting.status] ?? '',
      });
    const status = done ? '' : describeStatus(painting);
    const show = el('button', {
      type: 'button', className: 'history-show', disabled: !done,
      'aria-current': painting.id === currentId ? 'true' : false,
      'aria-label': `${label}${when ? `, ${when}` : ''}${status ? `, ${status}` : ''}${done ? ': show' : ''}`,
    }, [
      thumb,
      el('span', { className: 'history-text' }, [
        el('span', { className: 'history-name', textContent: label }),
        el('span', { className: 'history-meta', textContent: [when, status].filter(Boolean).join(' · ') }),
      ]),
    ]);
    const removable = painting.status === 'done' || painting.status === 'failed' || painting.status === 'cancelled';
    const remove = removable ? el('button', {
      type: 'button', className: 'icon-button history-delete', textContent: '×',
      'aria-label': `Delete ${label}${when ? ` from ${when}` : ''}`, title: 'Delete',
    }) : null;
    const li = el('li', { className: 'history-item', dataset: { id: painting.id, status: painting.status } },
      [show, remove]);
    const removers = [listen(show, 'click', () => select(painting.id))];
    if (remove) {
      removers.push(listen(remove, 'click', async () => {
        try {
          await api.deletePainting(painting.id);
          onDelete(painting);
          await refresh();
          view.refresh.focus(); // the deleted item's button is gone
        } catch (err) {
          onError(err);
        }
      }));
    }
    return { li, remove: combine(removers) };
  }

  function render() {
    itemRemovers();
    const items = paintings.map(item);
    itemRemovers = combine(items.map((i) => i.remove));
    view.list.replaceChildren(...items.map((i) => i.li));
    view.empty.hidden = paintings.length > 0;
  }

  function select(id) {
    const painting = paintings.find((p) => p.id === id);
    if (!painting) return;
    markCurrent(id);
    onSelect(painting);
  }

  function markCurrent(id) {
    currentId = id;
    for (const li of view.list.children) {
      const button = li.querySelector('.history-show');
      if (li.dataset.id === id) button.setAttribute('aria-current', 'true');
      else button.removeAttribute('aria-current');
    }
  }

  let asked = 0;
  async function refresh() {
    const ticket = ++asked;
    try {
      const list = await api.listPaintings();
      if (ticket !== asked) return; // a later refresh was asked for; its answer wins
      paintings = list;
      render();
    } catch (err) {
      if (ticket === asked) onError(err);
    }
  }

  const removeRefresh = listen(view.refresh, 'click', refresh);

  return {
    refresh,
    markCurrent,
    destroy() {
      removeRefresh();
      itemRemovers();
    },
  };
}
