// The page of a `tandem bench` folder: per table (a task, or a variant of one: `task[variant]`),
// its controllers side by side (each metric's mean and 95 % interval over seeds, from
// bench.json), its claims with their levels (holds, holds on the mean, fails) and the interval
// each was judged on, and the controllers' learning curves (per-cycle metrics averaged over
// seeds, from the runs' folders).
import { el, section, keyValueTable } from './dom.js';
import { formatNumber, formatValue } from './format.js';
import { learningCurves } from './plots.js';
import { header, nav } from './views.js';
import { controllerMetricsTable, intervalSpan, keyNames, meanCycleCurves, runsTable } from './controllers.js';

/** A mean and, over two or more samples, its interval; from bench.json's {mean, ci95, count}. */
function statsCell(stats) {
  const s = stats ?? {};
  const n = s.count ?? 0;
  const ci = Array.isArray(s.ci95) ? s.ci95 : [null, null];
  return { n, mean: n > 0 ? s.mean : NaN, extra: n >= 2 ? intervalSpan(ci[0], ci[1]) : null };
}

/** A table's name: `task`, or `task[variant]` (bench.json's `name`; older files have `task` only). */
export function tableName(task) {
  return task.name ?? task.task ?? '?';
}

/** A claim's level: bench.json's `level`, or from `holds` for a bench.json from before levels. */
export function claimLevel(c) {
  return c.level ?? (c.holds === true ? 'holds' : 'fails');
}

const kLevelBadge = { holds: 'ok', 'holds on the mean': 'diverged', fails: 'failed' };

/** The interval a claim's level was judged on: '[low, high]' with what it is of, or why none. */
function judgedCell(c) {
  const iv = c.interval;
  if (!iv) return el('td', { 'data-col': 'judged', text: '' });
  const ci = Array.isArray(iv.ci95) ? iv.ci95 : [null, null];
  const kind = { t: 'Student t', welch: 'Welch', point: 'zero variance' }[iv.kind];
  if (!kind) return el('td', { 'data-col': 'judged', text: 'none (1 seed)' });
  return el('td', { 'data-col': 'judged', 'data-kind': iv.kind },
    el('span', { class: 'tr-why', text: `${kind}, ${iv.of} vs ${formatNumber(iv.against)}` }),
    intervalSpan(ci[0], ci[1]));
}

function claimsTable(task) {
  const rows = (task.claims ?? []).map((c) => {
    const { mean, extra } = statsCell(c.lhs);
    const level = claimLevel(c);
    return el('tr', { 'data-task': tableName(task) },
      el('td', { 'data-col': 'claim' }, el('code', { text: c.claim ?? '' })),
      el('td', { class: 'num', 'data-col': 'mean' }, formatNumber(mean), extra),
      el('td', { class: 'num', 'data-col': 'bound', text: formatNumber(c.bound) }),
      judgedCell(c),
      el('td', { 'data-col': 'verdict' },
        el('span', { class: `tr-badge ${kLevelBadge[level] ?? 'failed'}`, text: level }),
        level !== 'holds' && c.reason ? el('span', { class: 'tr-status-detail', text: ` ${c.reason}` }) : null),
      el('td', { class: 'tr-why', text: c.why ?? '' }));
  });
  return el('table', { class: 'tr-table tr-claims' },
    el('thead', {}, el('tr', {}, ['claim', 'mean [95 % interval]', 'bound', '95 % interval judged', 'verdict', 'why']
      .map((h, i) => el('th', { class: i === 1 || i === 2 ? 'num' : undefined, text: h })))),
    el('tbody', {}, rows));
}

function timingTable(task, controllers) {
  const timing = task.timing ?? {};
  const names = keyNames(controllers.map((c) => timing[c]));
  const label = {
    real_time_factor: 'real-time factor',
    physics_share: 'physics share of wall time',
    control_share: 'control share of wall time',
    sensing_recording_share: 'sensing, task and recording share of wall time',
  };
  const body = el('tbody', {}, names.map((name) => el('tr', {}, el('th', { scope: 'row', text: label[name] ?? name }),
    controllers.map((c) => {
      const { mean, extra } = statsCell(timing[c]?.[name]);
      return el('td', { class: 'num' }, formatNumber(mean), extra);
    }))));
  return el('table', { class: 'tr-table tr-timing' },
    el('thead', {}, el('tr', {}, el('th', { text: 'timing' }), controllers.map((c) => el('th', { class: 'num', text: c })))),
    body);
}

function taskSection(task, runs, registry) {
  const name = tableName(task);
  const controllers = task.controllers ?? [];
  const summary = task.summary ?? {};
  const s = section(name, `task-${name}`);
  const seeds = task.seeds ?? 0;
  const facts = [`${seeds} seed${seeds === 1 ? '' : 's'}`, `${(task.runs ?? []).length} runs`];
  const ok = (task.runs ?? []).filter((r) => r.status === 'ok').length;
  facts.push(`${ok} ok`);
  if ((task.overrides ?? []).length) facts.push(`overrides ${task.overrides.join(' ')}`);
  s.append(el('p', { class: 'tr-note', text: facts.join(' · ') }));
  if (task.variant) {
    s.append(el('p', { class: 'tr-note', text: `Variant ${task.variant} of ${task.task}`
      + `${task.variant_why ? `: ${task.variant_why}` : ''}; its controllers are those its claims name.` }));
  }

  const names = keyNames(controllers.map((c) => summary[c]));
  const direction = (metric) => {
    for (const c of controllers) if (summary[c]?.[metric]?.direction) return summary[c][metric].direction;
    return '';
  };
  s.append(el('h3', { text: 'Metrics' }), names.length
    ? controllerMetricsTable(names, controllers, (c, metric) => statsCell(summary[c]?.[metric]),
      { keyPrefix: `${name}/`, better: direction })
    : el('p', { class: 'tr-note', text: 'No run wrote a metric.' }),
  el('p', { class: 'tr-note', text: 'Mean over seeds [95 % Student-t interval], as in bench.json; '
    + 'non-finite values are left out.' }));

  s.append(el('h3', { text: 'Claims' }), (task.claims ?? []).length
    ? claimsTable(task)
    : el('p', { class: 'tr-note', text: 'The task has no claims file.' }));

  s.append(el('h3', { text: 'Learning curves' }));
  const own = runs.filter((r) => r.task === name);
  const curves = meanCycleCurves(own, controllers);
  if (curves.length) {
    const box = el('div');
    s.append(box);
    learningCurves(box, curves, registry, `${name}: `);
  } else {
    s.append(el('p', { class: 'tr-note', text: 'No run of this task recorded per-cycle metrics.' }));
  }

  const folder = (r) => `runs/${name}/${r.controller}/seed-${r.seed}`;
  const withRecording = new Set(own.filter((r) => r.recording).map((r) => `${r.controller}/${r.seed}`));
  s.append(el('details', { class: 'tr-details' }, el('summary', { text: 'Runs and timing' }),
    runsTable(task.runs ?? [], [
      { title: 'folder', value: (r) => el('code', { text: folder(r) }) },
      { title: 'recording', value: (r) => (withRecording.has(`${r.controller}/${r.seed}`) ? 'yes' : 'no') }]),
    timingTable(task, controllers)));
  return s;
}

export function renderBench(app, data, api, registry) {
  const b = data.bench ?? {};
  const bench = b.bench ?? {};
  const runs = b.runs ?? [];
  const tasks = bench.tasks ?? [];
  const claims = bench.claims ?? {};
  const checked = claims.checked ?? 0;
  const failed = claims.failed ?? 0;
  const meanOnly = claims.holds_on_mean ?? 0;
  const runCount = tasks.reduce((n, t) => n + (t.runs ?? []).length, 0);
  const held = meanOnly ? `${checked - failed - meanOnly} of ${checked}, ${meanOnly} more on the mean only`
    : `${checked - failed} of ${checked}`;
  app.append(header(data.title ?? 'bench',
    [['tables', tasks.length], ['runs', runCount], ['claims held', held],
      ['quick', bench.quick], ['processes', bench.jobs],
      ['wall time', bench.wall_time_s === undefined ? undefined : `${formatNumber(Number(bench.wall_time_s.toPrecision(3)))} s`]],
    failed > 0 ? `failed: ${failed} claim${failed === 1 ? '' : 's'} failed` : 'ok'));
  app.append(nav([...tasks.map((t) => [`task-${tableName(t)}`, tableName(t)]), ['build', 'Bench info']]));
  for (const task of tasks) app.append(taskSection(task, runs, registry));

  const info = section('Bench info', 'build');
  const failures = claims.failures ?? [];
  if (failures.length) {
    info.append(el('h3', { text: 'Failed claims' }),
      el('ul', {}, failures.map((f) => el('li', {}, el('code', { text: f })))));
  }
  const meanOnlyList = claims.mean_only ?? [];
  if (meanOnlyList.length) {
    info.append(el('h3', { text: `Claims that hold only on the mean${claims.strict ? ' (failed under --strict)' : ''}` }),
      el('ul', {}, meanOnlyList.map((f) => el('li', {}, el('code', { text: f })))));
  }
  info.append(el('h3', { text: 'Build' }), keyValueTable(Object.entries(bench.build ?? {}), { format: formatValue }));
  app.append(info);

  api.recordingFrames = 0;
  api.setTime = (t) => registry.setTime(t);
  api.objectPosition = () => { throw new Error('a bench page has no scene recording'); };
}
