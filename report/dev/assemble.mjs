// Writes the report page exactly as `tandem report` does, from a DATA blob and the
// bundle. Usage: node report/dev/assemble.mjs DATA.json BUNDLE.js OUT.html
import { readFileSync, writeFileSync } from 'node:fs';

const [dataFile, bundleFile, outFile] = process.argv.slice(2);
if (!outFile || process.argv.length > 5) {
  console.error('usage: node report/dev/assemble.mjs DATA.json BUNDLE.js OUT.html');
  process.exit(2);
}

const dataText = readFileSync(dataFile, 'utf8').trim();
const title = String(JSON.parse(dataText).title ?? '');
const bundle = readFileSync(bundleFile, 'utf8');

const escapeHtml = (s) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;')
  .replace(/"/g, '&quot;').replace(/'/g, '&#39;');
// '<' appears in JSON only inside strings, where \u003c means the same character.
const data = dataText.replace(/</g, '\\u003c');

const html = '<!doctype html>\n'
  + `<html lang="en"><head><meta charset="utf-8"><title>tandem report: ${escapeHtml(title)}</title></head>\n`
  + '<body><div id="tandem-app"></div>\n'
  + `<script type="application/json" id="tandem-data">${data}</script>\n`
  + `<script>${bundle}</script>\n`
  + '</body></html>\n';
writeFileSync(outFile, html);
console.log(`${outFile}: ${html.length} bytes`);
