// Controllers side by side, shared by the compare page and the bench page: the metrics table
// (one row per metric, one column per controller), the table of runs and the learning curves
// averaged over seeds.
import { el } from './dom.js';
import { formatNumber, formatValue } from './format.js';
import { meanInterval } from './stats.js';
import { statusBadge } from './views.js';

/** Names of the keys of a list of objects, in the order they first appear. */
export function keyNames(objects) {
  const names = [];
  for (const o of objects) for (const k of Object.keys(o ?? {})) if (!names.includes(k)) names.push(k);
  return names;
}

/** '[low, high]' after a mean, in the muted style of the tables. */
export function intervalSpan(low, high) {
  return el('span', { class: 'tr-ci', text: ` [${formatNumber(low)}, ${formatNumber(high)}]` });
}

/**
 * The metrics table. cell(controller, name) gives {n, mean, extra}: the mean is the cell's
 * first text (what tandemReport.metricsTable() reads back), extra an optional node after it.
 * Cells carry data-name `${keyPrefix}${controller}/${name}`. better(name), when given, fills a
 * column saying whether lower or higher is better.
 */
export function controllerMetricsTable(names, controllers, cell, { keyPrefix = '', better = null } = {}) {
  const head = el('tr', {}, el('th', { text: 'metric' }), better ? el('th', { text: 'better' }) : null,
    controllers.map((c) => el('th', { class: 'num', text: c })));
  const body = el('tbody');
  for (const name of names) {
    const row = el('tr', {}, el('th', { scope: 'row', text: name }),
      better ? el('td', { class: 'unit', text: better(name) ?? '' }) : null);
    for (const c of controllers) {
      const { n, mean, extra } = cell(c, name);
      row.append(el('td', { class: 'num', 'data-name': `${keyPrefix}${c}/${name}`, 'data-n': n },
        formatNumber(mean), extra ?? null));
    }
    body.append(row);
  }
  return el('table', { class: 'tr-table tr-metrics tr-compare' }, el('thead', {}, head), body);
}

/**
 * One row per run: controller, seed, status, then columns [{title, value(run) -> text or
 * node}].
 */
export function runsTable(runs, columns = []) {
  return el('table', { class: 'tr-table' },
    el('thead', {}, el('tr', {}, ['controller', 'seed', 'status', ...columns.map((c) => c.title)]
      .map((h) => el('th', { text: h })))),
    el('tbody', {}, runs.map((r) => el('tr', {}, el('td', { text: r.controller }),
      el('td', { class: 'num', text: formatValue(r.seed) }), el('td', {}, statusBadge(r.status)),
      columns.map((c) => el('td', {}, c.value(r)))))));
}

/**
 * Per controller, the mean over its runs' seeds of each per-cycle metric: curves for
 * learningCurves(). runs are {controller, cycles: [{metric: value}]}; a cycle only some seeds
 * reached is the mean of those.
 */
export function meanCycleCurves(runs, controllers) {
  const curves = [];
  for (const c of controllers) {
    const own = runs.filter((r) => r.controller === c && Array.isArray(r.cycles) && r.cycles.length > 0);
    if (own.length === 0) continue;
    const n = Math.max(...own.map((r) => r.cycles.length));
    const cycles = [];
    for (let i = 0; i < n; ++i) {
      const entry = {};
      for (const k of keyNames(own.map((r) => r.cycles[i]))) {
        entry[k] = meanInterval(own.map((r) => r.cycles[i]?.[k])).mean;
      }
      cycles.push(entry);
    }
    curves.push({ label: own.length > 1 ? `${c} (mean of ${own.length} seeds)` : c, cycles });
  }
  return curves;
}
