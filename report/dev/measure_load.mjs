// Size and open time of report pages in headless Chromium (the browser test's flags: WebGL on
// SwiftShader, no GPU). A measurement for people, not a test: it prints, it asserts nothing.
// Usage: node report/dev/measure_load.mjs [--repeat N] [--chromium PATH] PAGE.html...
// For each page: its size, and over N fresh pages (default 5) the median and the range of the
// time from navigation start to tandemReport.ready, with the page's own parts of it.
import { createRequire } from 'node:module';
import { existsSync, statSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const require = createRequire(new URL('../package.json', import.meta.url));
const { chromium } = require('playwright-core');

const kChromiumArgs = ['--no-sandbox', '--use-angle=swiftshader-webgl', '--enable-unsafe-swiftshader',
  '--disable-dev-shm-usage'];

function usage(message) {
  console.error(`measure_load: ${message}`);
  console.error('usage: node report/dev/measure_load.mjs [--repeat N] [--chromium PATH] PAGE.html...');
  process.exit(2);
}

const args = process.argv.slice(2);
let repeat = 5;
let executablePath = '/usr/bin/chromium';
const pages = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--repeat') repeat = Number(args[++i]);
  else if (args[i] === '--chromium') executablePath = args[++i];
  else if (args[i].startsWith('--')) usage(`unknown option '${args[i]}'`);
  else pages.push(args[i]);
}
if (!Number.isInteger(repeat) || repeat < 1) usage('--repeat expects a whole number >= 1');
if (pages.length === 0) usage('no page given');
for (const p of pages) if (!existsSync(p)) usage(`no such page: ${p}`);
if (!existsSync(executablePath)) usage(`no Chromium at ${executablePath}`);

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

const browser = await chromium.launch({ executablePath, headless: true, args: kChromiumArgs });
try {
  for (const file of pages) {
    const url = pathToFileURL(resolve(file)).href;
    const ready = [];
    let timings = {};
    for (let i = 0; i < repeat; ++i) {
      const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
      await page.goto(url, { waitUntil: 'load' });
      await page.waitForFunction(() => window.tandemReport && window.tandemReport.ready === true, null,
        { timeout: 120000 });
      ready.push(await page.evaluate(() => window.tandemReport.readyTime_ms));
      timings = await page.evaluate(() => window.tandemReport.timings ?? {});
      await page.close();
    }
    const parts = Object.entries(timings).filter(([k]) => k !== 'script_start_ms')
      .map(([k, v]) => `${k} ${v.toFixed(0)}`).join(', ');
    console.log(`${file}: ${(statSync(file).size / 1e6).toFixed(1)} MB, ready after ${median(ready).toFixed(0)} ms `
      + `(median of ${repeat}, ${Math.min(...ready).toFixed(0)} to ${Math.max(...ready).toFixed(0)}); `
      + `script started at ${(timings.script_start_ms ?? NaN).toFixed(0)} ms; last: ${parts}`);
  }
} finally {
  await browser.close();
}
