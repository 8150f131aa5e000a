// Page pieces every kind of report uses: the header with its facts and status, the nav bar.
import { el } from './dom.js';
import { formatValue, statusClass } from './format.js';

/** A status ('ok', 'failed: why', 'diverged: what') as a coloured badge and its detail. */
export function statusBadge(status) {
  const s = String(status ?? 'unknown');
  const cls = statusClass(s);
  const colon = s.indexOf(':');
  const head = colon >= 0 ? s.slice(0, colon) : s;
  const detail = colon >= 0 ? s.slice(colon + 1).trim() : '';
  return [el('span', { class: `tr-badge ${cls}`, 'data-status': s, text: head }),
    detail ? el('span', { class: 'tr-status-detail', text: detail }) : null];
}

export function header(title, facts, status) {
  return el('header', { class: 'tr-header' },
    el('h1', {}, el('span', { class: 'tr-brand', text: 'tandem · ' }), title),
    status !== undefined ? statusBadge(status) : null,
    el('ul', { class: 'tr-facts' }, facts.filter(([, v]) => v !== undefined && v !== null)
      .map(([k, v]) => el('li', {}, `${k} `, el('b', { text: formatValue(v) })))));
}

export function nav(links) {
  return el('nav', { class: 'tr-nav' }, links.map(([id, text]) => el('a', { href: `#${id}`, text })));
}
