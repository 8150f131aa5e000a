// Bundles the run viewer (src/main.js, three.js, uPlot and uPlot's CSS) into one
// minified IIFE script for `tandem report`. Usage: node report/build.mjs OUTFILE
// The output depends only on the sources and the locked packages: no timestamps,
// no absolute paths, no source maps.
import { build } from 'esbuild';
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const reportDir = dirname(fileURLToPath(import.meta.url));

const outArg = process.argv[2];
if (!outArg || process.argv.length > 3) {
  console.error('usage: node report/build.mjs OUTFILE');
  process.exit(2);
}
const outFile = resolve(process.cwd(), outArg);

const result = await build({
  absWorkingDir: reportDir,
  entryPoints: [resolve(reportDir, 'src/main.js')],
  nodePaths: [resolve(reportDir, 'node_modules')],
  bundle: true,
  format: 'iife',
  platform: 'browser',
  target: ['es2020'],
  minify: true,
  legalComments: 'none',
  sourcemap: false,
  charset: 'utf8',
  loader: { '.css': 'text' },
  define: { 'process.env.NODE_ENV': '"production"' },
  write: false,
  logLevel: 'warning',
});

const code = result.outputFiles[0].text;
// The bundle is inlined into a <script> element: '</script' would end it early and
// '<!--' can switch the HTML parser into its escaped script states.
for (const bad of ['</script', '<!--']) {
  if (code.toLowerCase().includes(bad)) {
    console.error(`build.mjs: the bundle contains '${bad}', which cannot be inlined in a <script> element`);
    process.exit(1);
  }
}
mkdirSync(dirname(outFile), { recursive: true });
writeFileSync(outFile, code);
console.log(`${outArg}: ${code.length} bytes`);
