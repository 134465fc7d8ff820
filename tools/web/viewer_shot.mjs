// A picture of a map in the web viewer: opens artslam-server's page in headless Chromium with the token
// from $ARTSLAM_TOKEN (never on the command line), waits until the map is drawn and saves a screenshot.
//   node tools/web/viewer_shot.mjs --url http://127.0.0.1:8080 --map town --web-dir server/web -o viewer.png
import { resolve } from 'node:path';
import { launchChromium, viewerSettled } from './browser.mjs';

const argv = process.argv.slice(2);
const opt = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const url = opt('--url'), mapName = opt('--map'), out = opt('-o'), webDir = resolve(opt('--web-dir', 'server/web'));
if (!url || !mapName || !out) {
  console.error('usage: viewer_shot.mjs --url URL --map NAME [--session NAME] [--web-dir DIR] [--chromium PATH] -o FILE.png');
  process.exit(2);
}
const token = process.env.ARTSLAM_TOKEN || '';
const headers = token ? { Authorization: `Bearer ${token}` } : {};
const maps = await (await fetch(`${url}/v1/maps?name=${encodeURIComponent(mapName)}`, { headers })).json();
const map = maps.maps?.[0];
if (!map) { console.error(`viewer_shot: no map '${mapName}' on ${url}`); process.exit(1); }
let hash = `#map=${map.id}`;
if (opt('--session')) {
  const list = await (await fetch(`${url}/v1/maps/${map.id}/sessions?name=${encodeURIComponent(opt('--session'))}`, { headers })).json();
  if (list.sessions?.[0]) hash += `&session=${list.sessions[0].id}`;
}

const browser = await launchChromium(webDir, opt('--chromium', '/usr/bin/chromium'));
try {
  const page = await (await browser.newContext({ viewport: { width: 1400, height: 860 } })).newPage();
  await page.addInitScript((t) => localStorage.setItem('artslam.token', t), token);
  await page.goto(`${url}/${hash}`);
  const stats = await viewerSettled(page);
  if (opt('--session')) await page.waitForFunction(() => !document.getElementById('report').hidden, null, { timeout: 30_000 }).catch(() => {});
  await page.screenshot({ path: out });
  console.log(`viewer: ${out} (${stats.points_drawn} points drawn from ${stats.requests} region requests, ` +
              `${stats.trajectories} trajectories, ${stats.keyframes} keyframes, ${stats.loops} loop edges)`);
} finally {
  await browser.close();
}
