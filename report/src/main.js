// tandem's run viewer: builds the whole report page from the JSON in #tandem-data.
import uplotCss from 'uplot/dist/uPlot.min.css';
import appCss from './style.css';
import { el, section, keyValueTable } from './dom.js';
import { formatNumber, formatValue, parseNumber, unitOf } from './format.js';
import { PlotRegistry, cycleOverlays, learningCurves, traceSection } from './plots.js';
import { meanInterval } from './stats.js';
import { Replay, kClearColor } from './replay.js';
import { header, nav } from './views.js';
import { controllerMetricsTable, keyNames, meanCycleCurves, runsTable } from './controllers.js';
import { renderBench } from './bench.js';

const consoleErrors = [];
window.addEventListener('error', (e) => consoleErrors.push(String(e.message ?? e)));
window.addEventListener('unhandledrejection', (e) => consoleErrors.push(String(e.reason ?? e)));

function injectStyles() {
  const style = document.createElement('style');
  style.textContent = `${uplotCss}\n${appCss}`;
  document.head.append(style);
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

/** '[low, high]' after a mean (a bench table's cell), read back as [low, high]. */
function parseInterval(text) {
  const m = /^\s*\[(.*),(.*)\]\s*$/.exec(text ?? '');
  return m ? [parseNumber(m[1]), parseNumber(m[2])] : null;
}

/** Metric name -> [low, high] of the metrics tables' cells that show an interval. */
function readIntervals(root) {
  const out = {};
  for (const td of root.querySelectorAll('table.tr-metrics td[data-name]')) {
    const span = td.querySelector('.tr-ci');
    if (span) out[td.getAttribute('data-name')] = parseInterval(span.textContent);
  }
  return out;
}

/** The claims tables as a reader sees them: one entry per row. */
function readClaimsTable(root) {
  return [...root.querySelectorAll('table.tr-claims tbody tr')].map((tr) => {
    const cell = (k) => tr.querySelector(`[data-col="${k}"]`);
    const mean = cell('mean');
    const ci = mean?.querySelector('.tr-ci');
    return { task: tr.getAttribute('data-task'), claim: cell('claim')?.textContent ?? '',
      mean: parseNumber(mean?.firstChild ? mean.firstChild.textContent : ''),
      interval: ci ? parseInterval(ci.textContent) : null,
      bound: parseNumber(cell('bound')?.textContent ?? ''),
      judged: cell('judged')?.querySelector('.tr-ci') ? parseInterval(cell('judged').querySelector('.tr-ci').textContent) : null,
      judgedKind: cell('judged')?.getAttribute('data-kind') ?? 'none',
      verdict: cell('verdict')?.querySelector('.tr-badge')?.textContent ?? '' };
  });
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
    const learned = el('div');
    if (cycleOverlays(learned, run.trace, registry) > 0) {
      app.append(section('What was learned, per cycle', 'learned', learned));
    }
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

  const names = keyNames(listed.map((r) => r.metrics));
  const anyMulti = controllers.some((c) => listed.filter((r) => r.controller === c).length > 1);
  const table = controllerMetricsTable(names, controllers, (c, name) => {
    const { n, mean, half } = meanInterval(listed.filter((r) => r.controller === c).map((r) => r.metrics?.[name]));
    return { n, mean, extra: n <= 1 ? null
      : el('span', { class: 'tr-pm', text: ` ± ${formatNumber(Number(half.toPrecision(3)))}` }) };
  });
  app.append(section('Metrics', 'metrics', table, el('p', { class: 'tr-note', text: anyMulti
    ? 'Mean over seeds ± half-width of the 95 % Student-t interval; non-finite values are left out.'
    : 'One seed per controller: the values of the runs.' })));

  const runsSection = section('Runs', 'status', runsTable(listed));
  if (summary.summary !== undefined) {
    runsSection.append(el('details', { class: 'tr-details' }, el('summary', { text: 'Summary as written by tandem compare' }),
      el('pre', { text: JSON.stringify(summary.summary, null, 2) })));
  }
  app.append(runsSection);

  const curves = meanCycleCurves(runs.map((r) => ({ controller: r.controller, cycles: r.metrics?.cycles })),
    controllers);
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
    metricsIntervals: () => readIntervals(app),
    claimsTable: () => readClaimsTable(app),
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
    else if (data.kind === 'bench') renderBench(app, data, api, registry);
    else throw new Error(`unknown report kind '${data.kind}', expected 'run', 'compare' or 'bench'`);
  } catch (err) {
    app.append(el('p', { class: 'tr-error', text: `tandem report: ${err.message}` }));
    consoleErrors.push(String(err.message));
    throw err;
  }
  api.readyTime_ms = performance.now();
  api.ready = true;
}

main();
