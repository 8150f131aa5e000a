// tandem's run viewer: builds the whole report page from the JSON in #tandem-data.
import uplotCss from 'uplot/dist/uPlot.min.css';
import appCss from './style.css';
import { el, section, keyValueTable } from './dom.js';
import { formatNumber, formatValue, parseNumber, statusClass, unitOf } from './format.js';
import { PlotRegistry, learningCurves, traceSection } from './plots.js';
import { meanInterval } from './stats.js';
import { Replay, kClearColor } from './replay.js';

const consoleErrors = [];
window.addEventListener('error', (e) => consoleErrors.push(String(e.message ?? e)));
window.addEventListener('unhandledrejection', (e) => consoleErrors.push(String(e.reason ?? e)));

function injectStyles() {
  const style = document.createElement('style');
  style.textContent = `${uplotCss}\n${appCss}`;
  document.head.append(style);
}

function statusBadge(status) {
  const s = String(status ?? 'unknown');
  const cls = statusClass(s);
  const colon = s.indexOf(':');
  const head = colon >= 0 ? s.slice(0, colon) : s;
  const detail = colon >= 0 ? s.slice(colon + 1).trim() : '';
  return [el('span', { class: `tr-badge ${cls}`, 'data-status': s, text: head }),
    detail ? el('span', { class: 'tr-status-detail', text: detail }) : null];
}

function header(title, facts, status) {
  return el('header', { class: 'tr-header' },
    el('h1', {}, el('span', { class: 'tr-brand', text: 'tandem · ' }), title),
    status !== undefined ? statusBadge(status) : null,
    el('ul', { class: 'tr-facts' }, facts.filter(([, v]) => v !== undefined && v !== null)
      .map(([k, v]) => el('li', {}, `${k} `, el('b', { text: formatValue(v) })))));
}

function nav(links) {
  return el('nav', { class: 'tr-nav' }, links.map(([id, text]) => el('a', { href: `#${id}`, text })));
}

/** The metrics table's values as a reader sees them. */
function readMetricsTable(root) {
  const out = {};
  for (const td of root.querySelectorAll('table.tr-metrics td[data-name]')) {
    // A compare cell reads 'mean ± half-width': its first text node is the mean.
    out[td.getAttribute('data-name')] = parseNumber(td.firstChild ? td.firstChild.textContent : '');
  }
  return out;
}

function renderRun(app, data, api, registry) {
  const run = data.run ?? {};
  const m = run.metrics ?? {};
  const recording = run.recording && (run.recording.frames?.time_s?.length ?? 0) > 0 ? run.recording : null;
  app.append(header(data.title ?? `${m.task} ${m.controller} seed ${m.seed}`,
    [['task', m.task], ['controller', m.controller], ['seed', m.seed], ['plant', m.plant]], m.status));
  const links = [['metrics', 'Metrics'], ['params', 'Parameters']];
  if (recording) links.push(['replay', 'Replay']);
  if (run.trace) links.push(['traces', 'Traces']);
  if (Array.isArray(m.cycles) && m.cycles.length) links.push(['cycles', 'Learning curves']);
  links.push(['build', 'Run info']);
  app.append(nav(links));

  const metrics = Object.entries(m.metrics ?? {});
  const params = Object.entries(m.params ?? {});
  app.append(el('div', { class: 'tr-columns' },
    section('Metrics', 'metrics', metrics.length
      ? keyValueTable(metrics, { className: 'tr-metrics', format: formatNumber, unit: (name) => unitOf(name).unit })
      : el('p', { class: 'tr-note', text: 'The run wrote no metrics.' })),
    section('Parameters', 'params', params.length
      ? keyValueTable(params, { className: 'tr-params', format: formatValue })
      : el('p', { class: 'tr-note', text: 'The run has no parameters.' }))));

  let replay = null;
  if (recording) {
    const s = section('Replay', 'replay');
    app.append(s);
    const start = performance.now();
    replay = new Replay(s, recording, (t) => registry.setTime(t));
    api.timings.replay_ms = performance.now() - start;
  }
  if (run.trace) {
    const s = section('Traces', 'traces', el('p', { class: 'tr-note', text: recording
      ? 'Click a plot to move the replay to that time; drag to zoom, double-click to zoom out.'
      : 'Drag to zoom, double-click to zoom out.' }));
    app.append(s);
    const start = performance.now();
    traceSection(s, run.trace, registry);
    api.timings.traces_ms = performance.now() - start;
  }
  if (Array.isArray(m.cycles) && m.cycles.length) {
    const s = section('Learning curves', 'cycles');
    app.append(s);
    learningCurves(s, [{ label: m.controller ?? 'run', cycles: m.cycles }], registry);
  }
  app.append(runInfo(m));

  registry.onSeek = (t) => api.setTime(t);
  api.recordingFrames = replay ? replay.frameCount : 0;
  api.setTime = (t) => {
    if (replay) replay.setTime(t);
    else registry.setTime(t);
  };
  api.objectPosition = (name) => {
    if (!replay) throw new Error('the run has no scene recording');
    return replay.objectPosition(name);
  };
  api.replay = replay;
}

function runInfo(m) {
  const s = section('Run info', 'build');
  const cols = el('div', { class: 'tr-columns' });
  const known = new Set(['task', 'controller', 'seed', 'status', 'plant', 'params', 'metrics', 'cycles', 'timing', 'build']);
  const objects = [['Timing', m.timing], ['Build', m.build]];
  const extra = Object.entries(m).filter(([k]) => !known.has(k));
  if (extra.length) objects.push(['Other', Object.fromEntries(extra)]);
  for (const [title, obj] of objects) {
    if (!obj || typeof obj !== 'object') continue;
    const box = el('div', {}, el('h3', { text: title }), keyValueTable(Object.entries(obj), { format: formatValue }));
    if (obj === m.timing && m.timing.sim_time_s && m.timing.wall_time_s) {
      const factor = Number((m.timing.sim_time_s / m.timing.wall_time_s).toPrecision(4));
      box.append(el('p', { class: 'tr-note', text: `real-time factor ${formatNumber(factor)}` }));
    }
    cols.append(box);
  }
  s.append(cols);
  return s;
}

function renderCompare(app, data, api, registry) {
  const cmp = data.compare ?? {};
  const summary = cmp.compare ?? {};
  const runs = cmp.runs ?? [];
  const listed = summary.runs ?? runs.map((r) => ({ controller: r.controller, seed: r.seed,
    status: r.metrics?.status, metrics: r.metrics?.metrics ?? {} }));
  const controllers = summary.controllers ?? [...new Set(listed.map((r) => r.controller))];
  const seeds = summary.seeds ?? [...new Set(listed.map((r) => r.seed))];
  app.append(header(data.title ?? `${summary.task} comparison`,
    [['task', summary.task], ['controllers', controllers.join(', ')], ['seeds', seeds.join(', ')],
      ['runs', listed.length]]));
  app.append(nav([['metrics', 'Metrics'], ['status', 'Runs'], ['cycles', 'Learning curves'], ['traces', 'Traces']]));

  const names = [];
  for (const r of listed) for (const k of Object.keys(r.metrics ?? {})) if (!names.includes(k)) names.push(k);
  const anyMulti = controllers.some((c) => listed.filter((r) => r.controller === c).length > 1);
  const table = el('table', { class: 'tr-table tr-metrics tr-compare' },
    el('thead', {}, el('tr', {}, el('th', { text: 'metric' }), controllers.map((c) => el('th', { class: 'num', text: c })))));
  const body = el('tbody');
  for (const name of names) {
    const row = el('tr', {}, el('th', { scope: 'row', text: name }));
    for (const c of controllers) {
      const values = listed.filter((r) => r.controller === c).map((r) => r.metrics?.[name]);
      const { n, mean, half } = meanInterval(values);
      const cell = el('td', { class: 'num', 'data-name': `${c}/${name}`, 'data-n': n });
      if (n <= 1) cell.append(formatNumber(mean));
      else cell.append(formatNumber(mean), el('span', { class: 'tr-pm', text: ` ± ${formatNumber(Number(half.toPrecision(3)))}` }));
      row.append(cell);
    }
    body.append(row);
  }
  table.append(body);
  app.append(section('Metrics', 'metrics', table, el('p', { class: 'tr-note', text: anyMulti
    ? 'Mean over seeds ± half-width of the 95 % Student-t interval; non-finite values are left out.'
    : 'One seed per controller: the values of the runs.' })));

  const statusTable = el('table', { class: 'tr-table' },
    el('thead', {}, el('tr', {}, ['controller', 'seed', 'status'].map((h) => el('th', { text: h })))),
    el('tbody', {}, listed.map((r) => el('tr', {}, el('td', { text: r.controller }),
      el('td', { class: 'num', text: formatValue(r.seed) }), el('td', {}, statusBadge(r.status))))));
  const runsSection = section('Runs', 'status', statusTable);
  if (summary.summary !== undefined) {
    runsSection.append(el('details', { class: 'tr-details' }, el('summary', { text: 'Summary as written by tandem compare' }),
      el('pre', { text: JSON.stringify(summary.summary, null, 2) })));
  }
  app.append(runsSection);

  const curves = [];
  for (const c of controllers) {
    const own = runs.filter((r) => r.controller === c && Array.isArray(r.metrics?.cycles));
    if (own.length === 0) continue;
    const n = Math.max(...own.map((r) => r.metrics.cycles.length));
    const cycles = [];
    for (let i = 0; i < n; ++i) {
      const entry = {};
      const keys = new Set(own.flatMap((r) => Object.keys(r.metrics.cycles[i] ?? {})));
      for (const k of keys) entry[k] = meanInterval(own.map((r) => r.metrics.cycles[i]?.[k])).mean;
      cycles.push(entry);
    }
    curves.push({ label: own.length > 1 ? `${c} (mean of ${own.length} seeds)` : c, cycles });
  }
  const cs = section('Learning curves', 'cycles');
  app.append(cs);
  if (curves.length) learningCurves(cs, curves, registry);
  else cs.append(el('p', { class: 'tr-note', text: 'No run recorded per-cycle metrics.' }));

  const traced = runs.filter((r) => r.trace);
  const ts = section('Traces', 'traces');
  app.append(ts);
  if (traced.length === 0) ts.append(el('p', { class: 'tr-note', text: 'No run carries a trace.' }));
  for (const r of traced) traceSection(ts, r.trace, registry, `${r.controller} seed ${r.seed}: `);

  api.recordingFrames = 0;
  api.setTime = (t) => registry.setTime(t);
  api.objectPosition = () => { throw new Error('a comparison has no scene recording'); };
}

function main() {
  injectStyles();
  const app = document.getElementById('tandem-app') ?? document.body.appendChild(el('div', { id: 'tandem-app' }));
  const registry = new PlotRegistry();
  const api = {
    ready: false,
    kind: null,
    recordingFrames: 0,
    consoleErrors,
    clearColor: [(kClearColor >> 16) & 255, (kClearColor >> 8) & 255, kClearColor & 255],
    setTime: () => {},
    objectPosition: () => { throw new Error('not ready'); },
    plotPointCounts: () => registry.pointCounts(),
    plotInfo: () => registry.info(),
    metricsTable: () => readMetricsTable(app),
    readyTime_ms: null,
    timings: {},
  };
  window.tandemReport = api;
  try {
    const source = document.getElementById('tandem-data');
    if (!source) throw new Error('the page has no #tandem-data element');
    const start = performance.now();
    const data = JSON.parse(source.textContent);
    api.timings.parse_ms = performance.now() - start;
    api.timings.script_start_ms = start;
    api.kind = data.kind;
    if (data.kind === 'run') renderRun(app, data, api, registry);
    else if (data.kind === 'compare') renderCompare(app, data, api, registry);
    else throw new Error(`unknown report kind '${data.kind}', expected 'run' or 'compare'`);
  } catch (err) {
    app.append(el('p', { class: 'tr-error', text: `tandem report: ${err.message}` }));
    consoleErrors.push(String(err.message));
    throw err;
  }
  api.readyTime_ms = performance.now();
  api.ready = true;
}

main();
