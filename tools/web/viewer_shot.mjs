// A picture of a map in the web viewer: opens artslam-server's page in headless Chromium with the token
// from $ARTSLAM_TOKEN (never on the command line), waits until the map is drawn and saves a screenshot.
// --measure also times it: first points and a settled view from page load, one orbit of the camera
// (frame time with the GPU waited for, and the page's own JavaScript per frame), memory, long tasks.
//   node tools/web/viewer_shot.mjs --url http://127.0.0.1:8080 --map town --web-dir server/web -o viewer.png
import { resolve } from 'node:path';
import { launchChromium, viewerSettled } from './browser.mjs';

const argv = process.argv.slice(2);
const measure = argv.includes('--measure');
const opt = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const url = opt('--url'), mapName = opt('--map'), out = opt('-o'), webDir = resolve(opt('--web-dir', 'server/web'));
if (!url || !mapName || !out) {
  console.error('usage: viewer_shot.mjs --url URL --map NAME [--session NAME] [--web-dir DIR] [--chromium PATH] [--measure] -o FILE.png');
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
  const start = Date.now();
  await page.goto(`${url}/${hash}`);
  await page.waitForFunction(() => window.__viewer?.stats().points_drawn > 0, null, { timeout: 120_000, polling: 20 });
  const firstPoints = Date.now() - start;
  const stats = await viewerSettled(page);
  const settled = Date.now() - start - 1000;  // viewerSettled waits 1 s of quiet
  if (measure) {
    const orbit = await page.evaluate(() => window.__viewer.orbit(120));
    const after = await page.evaluate(() => window.__viewer.stats());
    const heapMb = await page.evaluate(() => (performance.memory ? performance.memory.usedJSHeapSize / 1e6 : null));
    console.log('MEASURE ' + JSON.stringify({ map: mapName, keyframes: map.keyframes, first_points_ms: firstPoints, settled_ms: settled,
      orbit_frame_ms: orbit.frame_ms, orbit_js_ms: orbit.js_ms, heap_mb: heapMb, points_drawn: stats.points_drawn,
      points_loaded: stats.points_loaded, tiles: stats.nodes_chosen, requests: stats.requests, mb_fetched: stats.bytes / 1e6,
      long_tasks_loading: stats.long_tasks, longest_task_loading_ms: stats.longest_task_ms, long_tasks_orbit: after.long_tasks - stats.long_tasks }));
    await viewerSettled(page);
  }
  if (opt('--session')) await page.waitForFunction(() => !document.getElementById('report').hidden, null, { timeout: 30_000 }).catch(() => {});
  await page.screenshot({ path: out });
  console.log(`viewer: ${out} (${stats.points_drawn} points drawn from ${stats.requests} region requests, ` +
              `${stats.trajectories} trajectories, ${stats.keyframes} keyframes, ${stats.loops} loop edges)`);
} finally {
  await browser.close();
}
