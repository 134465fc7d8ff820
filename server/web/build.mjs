// Builds the viewer into one folder that artslam-server serves at / (index.html, viewer.js, viewer.css):
// `node build.mjs OUT_DIR`. three.js is bundled from node_modules (npm ci), so the page needs no network.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out) {
  console.error('usage: node build.mjs OUT_DIR');
  process.exit(2);
}
mkdirSync(out, { recursive: true });
await build({
  entryPoints: [join(here, 'src', 'main.js')],
  bundle: true,
  minify: true,
  sourcemap: false,
  format: 'esm',
  target: ['es2020'],
  outfile: join(out, 'viewer.js'),
  logLevel: 'warning',
  legalComments: 'eof',
});
for (const f of ['index.html', 'viewer.css', 'favicon.svg']) copyFileSync(join(here, f), join(out, f));
console.log(`viewer built in ${out}`);
