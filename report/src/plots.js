// Trace plots and learning curves on uPlot, with one shared time cursor.
import uPlot from 'uplot';
import { el } from './dom.js';
import { formatNumber, unitOf } from './format.js';

export const kMaxPlotRows = 20000;

/** 2 -> '2nd', 3 -> '3rd', 11 -> '11th'. */
export function ordinal(k) {
  const tens = k % 100;
  const suffix = tens >= 11 && tens <= 13 ? 'th' : ({ 1: 'st', 2: 'nd', 3: 'rd' }[k % 10] ?? 'th');
  return `${k}${suffix}`;
}

const kPalette = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b',
  '#e377c2', '#17becf', '#7f7f7f', '#bcbd22'];

export function paletteColor(i) {
  return kPalette[i % kPalette.length];
}

/** Every plot on the page, for the cursor and the test API. */
export class PlotRegistry {
  constructor() {
    this.plots = [];
    this.time_s = null;
    this.onSeek = null;
    window.addEventListener('resize', () => this.resize());
  }

  add(entry) {
    this.plots.push(entry);
    if (entry.kind === 'trace') {
      const line = el('div', { class: 'tr-time-cursor' });
      const u = entry.uplot;
      u.over.append(line);
      // A click (not a drag-to-zoom) on a trace plot moves the shared time there.
      let downX = null;
      u.over.addEventListener('mousedown', (e) => { downX = e.clientX; });
      u.over.addEventListener('mouseup', (e) => {
        if (downX !== null && Math.abs(e.clientX - downX) < 3 && this.onSeek && u.cursor.left >= 0) {
          this.onSeek(u.posToVal(u.cursor.left, 'x'));
        }
        downX = null;
      });
      entry.cursorLine = line;
      this.placeCursor(entry);
    }
  }

  setTime(t) {
    this.time_s = t;
    for (const p of this.plots) if (p.cursorLine) this.placeCursor(p);
  }

  placeCursor(p) {
    if (this.time_s === null) {
      p.cursorLine.style.display = 'none';
      return;
    }
    const x = p.uplot.valToPos(this.time_s, 'x');
    p.cursorLine.style.display = Number.isFinite(x) ? 'block' : 'none';
    p.cursorLine.style.left = `${x}px`;
  }

  resize() {
    for (const p of this.plots) {
      const w = plotWidth(p.container);
      if (w !== p.uplot.width) p.uplot.setSize({ width: w, height: p.uplot.height });
      if (p.cursorLine) this.placeCursor(p);
    }
  }

  pointCounts() {
    const counts = {};
    for (const p of this.plots) counts[p.title] = p.points;
    return counts;
  }

  info() {
    return this.plots.map((p) => ({ title: p.title, kind: p.kind, points: p.points,
      series: p.uplot.series.length - 1, rows: p.rows, decimation: p.decimation }));
  }
}

function plotWidth(container) {
  const w = container.clientWidth;
  return Math.max(320, Math.floor(w > 0 ? w : 900));
}

function axisValues(u, splits) {
  return splits.map((v) => (v === null ? '' : formatNumber(Number(v.toPrecision(6)))));
}

function makePlot(container, { title, xLabel, yLabel, series, data, height = 260, points = false, xIncrs }) {
  const opts = {
    title,
    width: plotWidth(container),
    height,
    scales: { x: { time: false } },
    legend: { live: true },
    cursor: { drag: { x: true, y: false } },
    series: [
      { label: xLabel, value: (u, v) => (v === null ? '–' : formatNumber(v)) },
      ...series.map((s) => ({
        label: s.label,
        stroke: s.color,
        width: 1.5,
        dash: s.dashed ? [6, 4] : undefined,
        spanGaps: false,
        points: { show: points, size: 6, fill: s.color },
        value: (u, v) => (v === null || v === undefined ? '–' : formatNumber(Number(v.toPrecision(6)))),
      })),
    ],
    axes: [
      { label: xLabel, values: axisValues, grid: { stroke: '#e6e8eb' }, ...(xIncrs ? { incrs: xIncrs } : {}) },
      { label: yLabel, values: axisValues, size: 70, grid: { stroke: '#e6e8eb' } },
    ],
  };
  return new uPlot(opts, data, container);
}

const kDashedWords = /(^|_)(desired|reference|ref|des)(_|$)/;
const isDashed = (name) => /desired|reference/.test(name);
const baseName = (name) => name.replace(kDashedWords, '$1').replace(/__+/g, '_').replace(/^_|_$/g, '');

/** Groups trace columns by unit: forces (_n), positions (_m), the rest. */
export function groupColumns(columns) {
  const groups = [
    { key: 'forces', title: 'Forces', unit: 'N', columns: [] },
    { key: 'positions', title: 'Positions', unit: 'm', columns: [] },
    { key: 'other', title: 'Other signals', unit: '', columns: [] },
  ];
  columns.forEach((name, index) => {
    if (index === 0 && name === 'time_s') return;
    const g = name.endsWith('_n') ? groups[0] : name.endsWith('_m') ? groups[1] : groups[2];
    g.columns.push({ name, index });
  });
  return groups.filter((g) => g.columns.length > 0);
}

/**
 * Every k-th row of a trace, k chosen so that at most kMaxPlotRows are drawn. A trace that
 * `tandem report` already thinned carries its k as `decimation` and only the kept rows.
 */
export function decimate(trace) {
  const rows = trace.rows ?? (trace.data[0] ? trace.data[0].length : 0);
  if (Number.isInteger(trace.decimation) && trace.decimation >= 1) {
    return { rows, k: trace.decimation, pick: (col) => (col ? col.map((v) => (v === undefined ? null : v)) : []) };
  }
  const k = rows > kMaxPlotRows ? Math.ceil(rows / kMaxPlotRows) : 1;
  const pick = (col) => {
    if (!col) return [];
    if (k === 1) return col.map((v) => (v === null ? null : v));
    const out = [];
    for (let i = 0; i < rows; i += k) out.push(col[i] === undefined ? null : col[i]);
    return out;
  };
  return { rows, k, pick };
}

/**
 * Builds the trace plots of one run into parent and registers them; prefix goes in front
 * of each title (to tell runs apart on a compare page).
 */
export function traceSection(parent, trace, registry, prefix = '') {
  const columns = trace.columns ?? [];
  if (columns.length === 0 || !trace.data || trace.data.length === 0) {
    parent.append(el('p', { class: 'tr-note', text: 'The trace has no columns.' }));
    return;
  }
  const { rows, k, pick } = decimate(trace);
  const hasTime = columns[0] === 'time_s';
  const x = hasTime ? pick(trace.data[0]) : Array.from({ length: pick(trace.data[0]).length }, (_, i) => i * k);
  const colorOf = new Map();
  for (const g of groupColumns(columns)) {
    const wrap = el('div', { class: 'tr-plot' });
    parent.append(wrap);
    const series = g.columns.map((c) => {
      const base = baseName(c.name);
      if (!colorOf.has(base)) colorOf.set(base, paletteColor(colorOf.size));
      const { label, unit } = unitOf(c.name);
      return { label: unit ? `${label} [${unit}]` : label, color: colorOf.get(base),
        dashed: isDashed(c.name) };
    });
    const units = new Set(g.columns.map((c) => unitOf(c.name).unit));
    const yLabel = g.unit ? `${g.title.toLowerCase()} [${g.unit}]`
      : units.size === 1 && !units.has('') ? `[${[...units][0]}]` : 'value';
    const title = `${prefix}${g.title}`;
    const data = [x, ...g.columns.map((c) => pick(trace.data[c.index]))];
    const uplot = makePlot(wrap, { title, xLabel: hasTime ? 'time [s]' : 'row', yLabel, series, data });
    const every = trace.every && trace.every > 1 ? trace.every : 1;
    const notes = [];
    if (k > 1) notes.push(`every ${ordinal(k)} of ${rows} rows`);
    else notes.push(`${rows} rows`);
    if (every > 1) notes.push(`the run traced every ${every}-th control tick`);
    wrap.append(el('p', { class: 'tr-plot-note', text: notes.join('; ') }));
    registry.add({ title, kind: 'trace', points: x.length, rows, decimation: k, uplot, container: wrap });
  }
}

// The trace columns that hold what a learner learned, and the columns that number the windows
// (cycles, epochs) it learned over.
const kLearnedColumn = /(compensation|feedforward|c_ff|coupling)(_|$)/;
const kWindowColumns = ['cycle', 'epoch', 'period'];

/**
 * The papers' figures of learning (P3 Fig 8, P2 Fig 6): each learned signal of the trace (a
 * column matching kLearnedColumn) over the time within its window, one series per window
 * (cycle or epoch), from a trace with a window column. Returns the number of plots made.
 */
export function cycleOverlays(parent, trace, registry, prefix = '') {
  const columns = trace.columns ?? [];
  const windowIndex = columns.findIndex((c) => kWindowColumns.includes(c));
  if (windowIndex < 0 || columns[0] !== 'time_s' || !trace.data) return 0;
  const learned = columns.map((name, index) => ({ name, index })).filter((c) => kLearnedColumn.test(c.name));
  if (learned.length === 0) return 0;
  const { pick } = decimate(trace);
  const time = pick(trace.data[0]);
  const windowOf = pick(trace.data[windowIndex]);
  // Rows of each window, in order.
  const windows = [];
  for (let i = 0; i < time.length; ++i) {
    const w = windowOf[i];
    if (w === null) continue;
    if (windows.length === 0 || windows[windows.length - 1].id !== w) windows.push({ id: w, rows: [] });
    windows[windows.length - 1].rows.push(i);
  }
  if (windows.length === 0) return 0;
  const longest = windows.reduce((a, w) => Math.max(a, w.rows.length), 0);
  const first = windows.find((w) => w.rows.length === longest);
  const x = first.rows.map((i) => time[i] - time[first.rows[0]]);
  for (const c of learned) {
    const wrap = el('div', { class: 'tr-plot' });
    parent.append(wrap);
    const { label, unit } = unitOf(c.name);
    const column = pick(trace.data[c.index]);
    const series = windows.map((w, k) => ({ label: `${columns[windowIndex]} ${w.id + 1}`,
      color: paletteColor(k), dashed: false }));
    const data = [x, ...windows.map((w) => x.map((_, j) => (j < w.rows.length ? column[w.rows[j]] : null)))];
    const title = `${prefix}${label}${unit ? ` [${unit}]` : ''} per ${columns[windowIndex]}`;
    const uplot = makePlot(wrap, { title, xLabel: `time in the ${columns[windowIndex]} [s]`,
      yLabel: unit ? `[${unit}]` : label, series, data });
    registry.add({ title, kind: 'overlay', points: x.length, rows: windows.length, decimation: 1, uplot,
      container: wrap });
  }
  return learned.length;
}

// Cycles are whole numbers: ticks 1, 2, 5, 10, ... apart.
const kCycleTicks = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000];

/**
 * Learning curves: one small plot per metric of the cycles. curves is a list of
 * {label, cycles: [{metric: value}]}; several curves are overlaid. prefix goes in front of
 * each title (to tell tasks apart on a bench page).
 */
export function learningCurves(parent, curves, registry, prefix = '') {
  const names = [];
  for (const c of curves) {
    for (const cycle of c.cycles) {
      for (const [name, v] of Object.entries(cycle)) {
        if ((typeof v === 'number' || v === null) && !names.includes(name)) names.push(name);
      }
    }
  }
  if (names.length === 0) {
    parent.append(el('p', { class: 'tr-note', text: 'No per-cycle metrics were recorded.' }));
    return;
  }
  const n = Math.max(...curves.map((c) => c.cycles.length));
  const x = Array.from({ length: n }, (_, i) => i + 1);
  const grid = el('div', { class: 'tr-plot-grid' });
  parent.append(grid);
  for (const name of names) {
    const wrap = el('div', { class: 'tr-plot' });
    grid.append(wrap);
    const { label, unit } = unitOf(name);
    const series = curves.map((c, i) => ({ label: c.label, color: paletteColor(i), dashed: false }));
    const data = [x, ...curves.map((c) => x.map((_, i) => {
      const v = c.cycles[i] ? c.cycles[i][name] : null;
      return typeof v === 'number' ? v : null;
    }))];
    const title = `${prefix}${label}${unit ? ` [${unit}]` : ''} per cycle`;
    const uplot = makePlot(wrap, { title, xLabel: 'cycle', yLabel: unit ? `[${unit}]` : label,
      series, data, height: 220, points: true, xIncrs: kCycleTicks });
    registry.add({ title, kind: 'cycles', points: x.length, rows: n, decimation: 1, uplot, container: wrap });
  }
}
