// Browser test of a tandem report page: opens it in headless Chromium (through
// playwright-core, WebGL on SwiftShader) and checks what a reader would see.
// Usage:
//   node tests/report/browser_test.mjs --html FILE.html --metrics metrics.json
//     --trace-rows N --object NAME --out DIR [--chromium /usr/bin/chromium]
// Exits 0 when every check passes, 1 otherwise, 2 on bad arguments.
import { createRequire } from 'node:module';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const require = createRequire(new URL('../../report/package.json', import.meta.url));
const { chromium } = require('playwright-core');

// SwiftShader gives WebGL without a GPU; --no-sandbox because CI runs as root.
// With Debian's Chromium 156, 'swiftshader-webgl' loads the sample page in about 1.1 s
// where 'swiftshader' takes about 2.5 s (same ANGLE/SwiftShader renderer string).
// --disable-dev-shm-usage: a chroot or container may lack a large /dev/shm.
const kChromiumArgs = ['--no-sandbox', '--use-angle=swiftshader-webgl', '--enable-unsafe-swiftshader',
  '--disable-dev-shm-usage'];
const kRelTol = 1e-9;  // tables show 10 significant digits: relative error <= 5e-11 after rounding.
const kMaxPlotRows = 20000;

function parseArgs(argv) {
  const opts = { chromium: '/usr/bin/chromium' };
  const names = { '--html': 'html', '--metrics': 'metrics', '--trace-rows': 'traceRows',
    '--object': 'object', '--out': 'out', '--chromium': 'chromium' };
  for (let i = 0; i < argv.length; i += 2) {
    const key = names[argv[i]];
    if (!key || argv[i + 1] === undefined) usage(`unexpected argument '${argv[i]}'`);
    opts[key] = argv[i + 1];
  }
  for (const k of ['html', 'metrics', 'traceRows', 'object', 'out']) {
    if (opts[k] === undefined) usage(`missing --${k.replace('traceRows', 'trace-rows')}`);
  }
  opts.traceRows = Number(opts.traceRows);
  if (!Number.isInteger(opts.traceRows) || opts.traceRows < 0) usage('--trace-rows must be a whole number');
  return opts;
}

function usage(message) {
  console.error(`browser_test: ${message}`);
  console.error('usage: node tests/report/browser_test.mjs --html FILE.html --metrics metrics.json '
    + '--trace-rows N --object NAME --out DIR [--chromium /usr/bin/chromium]');
  process.exit(2);
}

const results = [];
function check(name, ok, detail) {
  results.push({ name, ok });
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}${detail ? `: ${detail}` : ''}`);
}

function sameNumber(a, b) {
  const nanA = a === null || Number.isNaN(a);
  const nanB = b === null || Number.isNaN(b);
  if (nanA || nanB) return nanA && nanB;
  if (a === b) return true;
  return Math.abs(a - b) <= kRelTol * Math.max(Math.abs(a), Math.abs(b));
}

function sameInterval(a, b) {
  return Array.isArray(a) && Array.isArray(b) && sameNumber(a[0], b[0]) && sameNumber(a[1], b[1]);
}

// A bench page: the tables' intervals and claims (with their levels and the intervals they were
// judged on) equal bench.json; each table's learning curves have one point per cycle and one
// series per controller whose runs (read from the bench folder's
// runs/<name>/<controller>/seed-<N>/metrics.json, name `task` or `task[variant]`) have cycles.
const tableName = (t) => t.name ?? t.task;

async function checkBench(page, bench, benchDir) {
  const intervals = await page.evaluate(() => window.tandemReport.metricsIntervals());
  const wantIntervals = {};
  for (const task of bench.tasks) {
    for (const [controller, metrics] of Object.entries(task.summary ?? {})) {
      for (const [name, stats] of Object.entries(metrics)) {
        if (stats.count >= 2) wantIntervals[`${tableName(task)}/${controller}/${name}`] = stats.ci95;
      }
    }
  }
  const names = Object.keys(wantIntervals);
  const bad = names.filter((k) => !sameInterval(intervals[k], wantIntervals[k]))
    .map((k) => `${k}: page ${JSON.stringify(intervals[k])}, bench.json ${JSON.stringify(wantIntervals[k])}`);
  const extra = Object.keys(intervals).filter((k) => !(k in wantIntervals));
  check('the metrics tables\' 95 % intervals equal bench.json', names.length > 0 && bad.length === 0 && extra.length === 0,
    [`${names.length} intervals`, extra.length ? `extra ${extra.join(', ')}` : '', bad.join('; ')].filter((x) => x).join('; '));

  const claims = await page.evaluate(() => window.tandemReport.claimsTable());
  const wantClaims = bench.tasks.flatMap((t) => (t.claims ?? []).map((c) => ({ table: tableName(t), ...c })));
  const wrong = [];
  wantClaims.forEach((c, i) => {
    const shown = claims[i];
    if (!shown) { wrong.push(`${c.table}: '${c.claim}' missing`); return; }
    const interval = c.lhs.count >= 2 ? c.lhs.ci95 : null;
    const judged = c.interval.kind === 'none' ? null : c.interval.ci95;
    if (shown.task !== c.table || shown.claim !== c.claim || shown.verdict !== c.level
      || !sameNumber(shown.mean, c.lhs.mean) || !sameNumber(shown.bound, c.bound)
      || (interval ? !sameInterval(shown.interval, interval) : shown.interval !== null)
      || shown.judgedKind !== c.interval.kind
      || (judged ? !sameInterval(shown.judged, judged) : shown.judged !== null)) {
      wrong.push(`${c.table}: '${c.claim}': page ${JSON.stringify(shown)}`);
    }
  });
  const count = (level) => wantClaims.filter((c) => c.level === level).length;
  check('the claims tables equal bench.json', wantClaims.length > 0 && claims.length === wantClaims.length && wrong.length === 0,
    `${claims.length} rows, ${wantClaims.length} claims (${count('holds')} hold, ${count('holds on the mean')} on the mean only, ${count('fails')} fail)${wrong.length ? `; ${wrong.join('; ')}` : ''}`);

  const plots = (await page.evaluate(() => window.tandemReport.plotInfo())).filter((p) => p.kind === 'cycles');
  let curvesChecked = 0;
  for (const task of bench.tasks) {
    const cyclesOf = (r) => {
      const file = join(benchDir, 'runs', tableName(task), r.controller, `seed-${r.seed}`, 'metrics.json');
      return JSON.parse(readFileSync(file, 'utf8')).cycles ?? [];
    };
    const lengths = new Map();
    const metricNames = new Set();
    for (const r of task.runs) {
      const cycles = cyclesOf(r);
      if (cycles.length === 0) continue;
      lengths.set(r.controller, Math.max(lengths.get(r.controller) ?? 0, cycles.length));
      for (const c of cycles) for (const [k, v] of Object.entries(c)) if (typeof v === 'number' || v === null) metricNames.add(k);
    }
    const points = Math.max(0, ...lengths.values());
    const own = plots.filter((p) => p.title.startsWith(`${tableName(task)}: `));
    check(`${tableName(task)}: ${metricNames.size} learning-curve plots`, own.length === metricNames.size, `${own.length} plots`);
    for (const p of own) {
      ++curvesChecked;
      check(`plot '${p.title}' draws ${points} cycles of ${lengths.size} controllers`,
        p.points === points && p.series === lengths.size, `${p.points} points, ${p.series} series`);
    }
  }
  console.log(`${curvesChecked} learning-curve plots checked`);
}

async function main() {
  const opts = parseArgs(process.argv.slice(2));
  const htmlPath = resolve(opts.html);
  const outDir = resolve(opts.out);
  if (!existsSync(htmlPath)) usage(`no such page: ${opts.html}`);
  if (!existsSync(opts.chromium)) usage(`no Chromium at ${opts.chromium} (Debian: apt-get install chromium)`);
  const metricsJson = JSON.parse(readFileSync(opts.metrics, 'utf8'));
  mkdirSync(outDir, { recursive: true });

  const browser = await chromium.launch({ executablePath: opts.chromium, headless: true, args: kChromiumArgs });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const errors = [];
    page.on('console', (msg) => { if (msg.type() === 'error') errors.push(`console: ${msg.text()}`); });
    page.on('pageerror', (err) => errors.push(`page error: ${err.message}`));
    await page.goto(pathToFileURL(htmlPath).href, { waitUntil: 'load' });
    try {
      await page.waitForFunction(() => window.tandemReport && window.tandemReport.ready === true, null,
        { timeout: 60000 });
    } catch (err) {
      check('page becomes ready', false, `tandemReport.ready not set within 60 s (${errors.join('; ') || err.message})`);
      return;
    }
    const loadTime_ms = await page.evaluate(() => window.tandemReport.readyTime_ms ?? performance.now());
    const info = await page.evaluate(() => ({ kind: window.tandemReport.kind,
      frames: window.tandemReport.recordingFrames }));
    console.log(`page kind ${info.kind}, ${info.frames} recording frames`);

    // 2. The 3D view drew something other than its clear colour.
    const pixels = await page.evaluate(() => {
      const canvas = document.querySelector('.tr-viewport canvas');
      if (!canvas) return null;
      const copy = document.createElement('canvas');
      copy.width = canvas.width;
      copy.height = canvas.height;
      const ctx = copy.getContext('2d');
      ctx.drawImage(canvas, 0, 0);
      const { data } = ctx.getImageData(0, 0, copy.width, copy.height);
      const bg = window.tandemReport.clearColor ?? [data[0], data[1], data[2]];
      let differ = 0;
      for (let i = 0; i < data.length; i += 4) {
        if (Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]) > 6) ++differ;
      }
      return { differ, total: copy.width * copy.height };
    });
    if (info.frames > 0) {
      check('the WebGL canvas has non-background pixels', pixels !== null && pixels.differ > 0.01 * pixels.total,
        pixels ? `${pixels.differ} of ${pixels.total} pixels differ from the clear colour` : 'no canvas');
    } else {
      check('no recording, so no WebGL canvas', pixels === null, pixels ? 'a canvas is present' : 'none present');
    }

    // 3. The named object moves between the first and the last frame.
    if (info.frames > 0) {
      const moved = await page.evaluate((name) => {
        const api = window.tandemReport;
        api.setTime(0);
        const a = api.objectPosition(name);
        const times = api.replay ? api.replay.times : null;
        api.setTime(times ? times[times.length - 1] : Number.MAX_VALUE);
        const b = api.objectPosition(name);
        return { a, b, d: Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) };
      }, opts.object).catch((err) => ({ error: err.message.split('\n')[0].replace(/^page\.evaluate: /, '') }));
      if (moved.error) check(`'${opts.object}' moves over the recording`, false, moved.error);
      else {
        check(`'${opts.object}' moves over the recording`, moved.d > 1e-3,
          `from [${moved.a.map((x) => x.toFixed(4))}] to [${moved.b.map((x) => x.toFixed(4))}], ${(moved.d * 1000).toFixed(1)} mm`);
      }
    } else {
      console.log(`NOTE the page has no scene recording: object '${opts.object}' not checked`);
      check('recordingFrames is 0 without a recording', info.frames === 0, `recordingFrames ${info.frames}`);
    }

    // 4. Every trace plot shows every row, or every k-th row past kMaxPlotRows.
    const plots = await page.evaluate(() => (window.tandemReport.plotInfo
      ? window.tandemReport.plotInfo()
      : Object.entries(window.tandemReport.plotPointCounts()).map(([title, points]) => ({ title, points, kind: 'trace' }))));
    const n = opts.traceRows;
    const k = n > kMaxPlotRows ? Math.ceil(n / kMaxPlotRows) : 1;
    const expected = Math.ceil(n / k);
    const tracePlots = plots.filter((p) => p.kind === 'trace');
    if (n > 0) check('the page has trace plots', tracePlots.length > 0, `${tracePlots.length} trace plots`);
    for (const p of tracePlots) {
      check(`plot '${p.title}' draws ${expected} points`, p.points === expected,
        `${p.points} points${k > 1 ? ` (${n} rows decimated by k = ceil(N / ${kMaxPlotRows}) = ${k})` : ''}`);
    }

    // 4b. The learned signals per cycle (a trace with a cycle or epoch column): one series per
    // cycle of metrics.json, each over the cycle's time.
    const overlays = plots.filter((p) => p.kind === 'overlay');
    const cycles = Array.isArray(metricsJson.cycles) ? metricsJson.cycles.length : 0;
    if (overlays.length > 0) {
      for (const p of overlays) {
        check(`plot '${p.title}' overlays the ${cycles} cycles`, p.series === cycles && p.points > 1,
          `${p.series} series of ${p.points} points`);
      }
    } else {
      console.log('NOTE no learned signal per cycle on this page');
    }

    // 5. The metrics table, read back from the page, equals metrics.json.
    const shown = await page.evaluate(() => window.tandemReport.metricsTable());
    // A comparison's table holds `controller/metric` -> mean over seeds, compare.json's summary;
    // a bench's `task/controller/metric`, bench.json's summaries.
    const isBench = Array.isArray(metricsJson.tasks);
    const source = isBench ? 'bench.json' : metricsJson.summary ? 'compare.json' : 'metrics.json';
    let want = metricsJson.metrics ?? {};
    if (isBench) {
      want = {};
      for (const task of metricsJson.tasks) {
        for (const [controller, metrics] of Object.entries(task.summary ?? {})) {
          for (const [name, stats] of Object.entries(metrics)) want[`${tableName(task)}/${controller}/${name}`] = stats.mean;
        }
      }
      await checkBench(page, metricsJson, dirname(resolve(opts.metrics)));
    } else if (metricsJson.summary && Array.isArray(metricsJson.runs)) {
      want = {};
      for (const [controller, metrics] of Object.entries(metricsJson.summary)) {
        for (const [name, stats] of Object.entries(metrics)) want[`${controller}/${name}`] = stats.mean;
      }
    }
    const wantNames = Object.keys(want).sort();
    const shownNames = Object.keys(shown).sort();
    const missing = wantNames.filter((k2) => !(k2 in shown));
    const extra = shownNames.filter((k2) => !(k2 in want));
    const wrong = wantNames.filter((k2) => k2 in shown && !sameNumber(shown[k2], want[k2]))
      .map((k2) => `${k2}: page ${shown[k2]}, metrics.json ${want[k2]}`);
    check(`the metrics table equals ${source}`, missing.length === 0 && extra.length === 0 && wrong.length === 0,
      [`${wantNames.length} metrics`, missing.length ? `missing ${missing.join(', ')}` : '',
        extra.length ? `extra ${extra.join(', ')}` : '', wrong.join('; ')].filter((s) => s).join('; '));

    // 1. No console errors or page errors, over everything above.
    const pageSeen = await page.evaluate(() => window.tandemReport.consoleErrors ?? []);
    for (const e of pageSeen) if (!errors.some((x) => x.includes(e))) errors.push(`tandemReport: ${e}`);
    check('no console or page errors', errors.length === 0, errors.join(' | '));

    // 6. Load time and a screenshot.
    console.log(`load time (navigation start to ready): ${loadTime_ms.toFixed(0)} ms`);
    const timings = await page.evaluate(() => window.tandemReport.timings ?? {});
    const parts = Object.entries(timings).map(([k2, v]) => `${k2} ${v.toFixed(0)}`);
    if (parts.length) console.log(`  of which (ms): ${parts.join(', ')}`);
    await page.evaluate(() => window.tandemReport.setTime(0));
    const png = resolve(outDir, 'report.png');
    await page.screenshot({ path: png, fullPage: true });
    console.log(`screenshot: ${png}`);
  } finally {
    await browser.close();
  }
}

main().then(() => {
  const failed = results.filter((r) => !r.ok).length;
  console.log(`${results.length - failed} passed, ${failed} failed`);
  process.exit(failed === 0 && results.length > 0 ? 0 : 1);
}, (err) => {
  console.error(`browser_test: ${err.stack ?? err}`);
  process.exit(1);
});
