// The web viewer in a real browser (issue 8): a throwaway artslam-server on loopback with its own store and
// token, a small simulated drive uploaded while headless Chromium (Debian's, driven by playwright-core)
// watches. Checks: the token is asked for, kept and used; the session is listed; its progress bar moves
// up to done; the canvas draws (pixels not all background); trajectories, keyframes and loop edges are
// drawn as the API lists them; a region download is a valid PCD inside the box; the accuracy report
// shows. (tools/web/viewer_shot.mjs --measure times the viewer on a map.)
//
// node tests/web/viewer_e2e.mjs --artslam BIN --server BIN --web-dir server/web --work DIR
//      [--frames 120] [--speed 8] [--scenario loop] [--drive DIR (instead of simulating)] [--screenshot FILE.png] [--min-loops N] [--chromium /usr/bin/chromium]
import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { launchChromium, viewerSettled } from '../../tools/web/browser.mjs';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1] && !all[i + 1].startsWith('--') ? all[i + 1] : true]);
  return acc;
}, []));
for (const need of ['artslam', 'server', 'web-dir', 'work'])
  if (!args[need]) { console.error(`viewer_e2e: --${need} is required`); process.exit(2); }
const webDir = resolve(args['web-dir']);
const work = resolve(args.work);
const frames = Number(args.frames || 120);
const chromiumPath = args.chromium || '/usr/bin/chromium';
const { parsePcd } = await import(pathToFileURL(join(webDir, 'src', 'pcd.js')).href);

const log = (...m) => console.log('[viewer_e2e]', ...m);
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
  return ok;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, fn, timeoutMs = 60_000, everyMs = 200) {
  const t0 = Date.now();
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await sleep(everyMs);
  }
}

// The share of a canvas screenshot's pixels that differ from the viewer's background colour (#101318).
function drawnShare(page, png) {
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let drawn = 0;
    for (let i = 0; i < d.length; i += 4)
      if (Math.abs(d[i] - 0x10) + Math.abs(d[i + 1] - 0x13) + Math.abs(d[i + 2] - 0x18) > 24) drawn += 1;
    return drawn / (d.length / 4);
  }, png.toString('base64'));
}

function readPcd(file) {
  const bytes = readFileSync(file);
  try {
    return { pcd: parsePcd(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length)), bytes: bytes.length };
  } catch (e) {
    log(`${file}: ${e.message}`);
    return { pcd: null, bytes: bytes.length };
  }
}

rmSync(work, { recursive: true, force: true });
mkdirSync(work, { recursive: true });
const drive = args.drive ? resolve(args.drive) : join(work, 'drive');
if (!args.drive) {
  log(`simulating ${frames} scans (${args.scenario || 'loop'})`);
  execFileSync(args.artslam, ['sim', '--scenario', args.scenario || 'loop', '--frames', String(frames), '--speed', String(args.speed || 8),
                              '--seed', '4', '-o', drive],
               { stdio: ['ignore', 'ignore', 'inherit'] });
}

const token = `viewer-${Math.random().toString(36).slice(2)}${Date.now()}`;
const env = { ...process.env, ARTSLAM_TOKEN: token };
const server = spawn(args.server, ['--port', '0', '--store', join(work, 'maps.db'), '--workers', '1'],
                     { env, stdio: ['ignore', 'pipe', 'pipe'] });
let serverOut = '', serverErr = '';
server.stdout.on('data', (d) => { serverOut += d; });
server.stderr.on('data', (d) => { serverErr += d; });
const children = [server];
let browser = null;
async function cleanUp() {
  if (browser) await browser.close().catch(() => {});
  for (const c of children) if (c.exitCode === null) c.kill('SIGTERM');
}
process.on('uncaughtException', async (e) => { console.error(e); await cleanUp(); process.exit(1); });

try {
  const url = await until('the server to listen', () => /listening on (\S+)/.exec(serverOut)?.[1], 20_000, 50);
  log(`server at ${url}`);
  check(/viewer at \/ from/.test(serverErr), 'the server found the built viewer');

  browser = await launchChromium(webDir, chromiumPath);
  const context = await browser.newContext({ viewport: { width: 1400, height: 860 }, acceptDownloads: true });
  const page = await context.newPage();
  const consoleErrors = [];
  // After a deletion, requests already in flight for what was deleted answer 404 (the browser logs each): not errors.
  let deleting = false;
  page.on('console', (m) => {
    if (m.type() === 'error' && !/401|Unauthorized/.test(m.text()) && !(deleting && /status of 404/.test(m.text())))
      consoleErrors.push(m.text());
  });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  // No token yet: the page must ask for one.
  await page.goto(url);
  await until('the token prompt', () => page.locator('#message').textContent().then((t) => /token/i.test(t)), 10_000);
  check(true, 'without a token the page asks for one');
  await page.fill('#token', token);
  await page.click('#token-form button[type=submit]');
  check(await page.evaluate(() => localStorage.getItem('artslam.token')) === token, 'the token is kept in the browser');

  // Upload while the page watches; the page must list the session and show its progress moving.
  const upload = spawn(args.artslam, ['upload', drive, '--server', url, '--map', 'town', '--session', 'drive1'],
                       { env, stdio: ['ignore', 'pipe', 'pipe'] });
  children.push(upload);
  let uploadOut = '';
  upload.stdout.on('data', (d) => { uploadOut += d; });
  upload.stderr.on('data', (d) => { uploadOut += d; });
  const uploaded = new Promise((r) => upload.on('exit', (code) => r(code)));

  await page.reload();  // the kept token is used from now on
  await until('the session in the list', () => page.locator('#sessions li[data-session]').count(), 30_000);
  check(true, 'the session is listed');
  const progress = [];
  const states = new Set();
  const t0 = Date.now();
  await until('the session to be done', async () => {
    const li = page.locator('#sessions li[data-session]').first();
    const [value, state] = await Promise.all([li.locator('progress').evaluate((p) => p.value), li.getAttribute('data-state')]);
    if (!progress.length || progress[progress.length - 1] !== value) progress.push(value);
    states.add(state);
    return state === 'done' || state === 'failed';
  }, Math.max(240_000, 1000 * frames), 150);
  log(`processed in ${((Date.now() - t0) / 1000).toFixed(1)} s; progress seen: ${progress.map((p) => p.toFixed(2)).join(' ')}; states: ${[...states].join(', ')}`);
  check(await uploaded === 0, `artslam upload exited 0${uploadOut.includes('ground truth') ? ' (sent the ground truth)' : ''}`);
  check(states.has('done'), 'the session ends done');
  check(progress.length >= 3 && progress.every((p, i) => i === 0 || p >= progress[i - 1]) && progress.at(-1) === 1,
        `the progress bar moved up to done in ${progress.length} steps`);

  // The drawn map: points streamed, trajectories, keyframes, loops as the API has them.
  const api = async (path) => (await fetch(url + path, { headers: { Authorization: `Bearer ${token}` } })).json();
  const session = (await api('/v1/maps/town/sessions')).sessions[0];
  const stats = await until('points, trajectory and keyframes drawn', async () => {
    const s = await page.evaluate(() => window.__viewer.stats());
    return s.points_drawn > 0 && s.in_flight === 0 && s.trajectories >= 1 && s.keyframes === session.keyframes ? s : null;
  }, 60_000, 250);
  log('viewer stats', JSON.stringify(stats));
  check(stats.points_drawn > 1000, `points drawn (${stats.points_drawn}) from ${stats.requests} region requests`);
  check(stats.trajectory_points === session.scans_processed, `the trajectory has every scan (${stats.trajectory_points})`);
  check(stats.keyframes === session.keyframes, `every keyframe is drawn (${stats.keyframes})`);
  const loops = await api('/v1/maps/town/loops');
  check(stats.loops === loops.count && stats.loops === session.loops && (args['min-loops'] === undefined || stats.loops >= Number(args['min-loops'])),
        `loop edges drawn as listed (${stats.loops})`);
  check(stats.errors === 0, 'no region request failed');

  // Pixels: the canvas as the user sees it, compared with the background colour.
  const png = await page.locator('#canvas').screenshot();
  const share = await drawnShare(page, png);
  check(share > 0.02, `the canvas draws: ${(100 * share).toFixed(1)} % of its pixels are not background`);

  // Colour by intensity: the same view, other colours.
  await page.selectOption('#colour-by', 'intensity');
  await sleep(300);
  const pngIntensity = await page.locator('#canvas').screenshot();
  check(!pngIntensity.equals(png) && (await drawnShare(page, pngIntensity)) > 0.02, 'colouring by intensity redraws the points');
  await page.selectOption('#colour-by', 'height');

  // Orbit, pan and zoom with the mouse move the camera.
  const canvasBox = await page.locator('#canvas').boundingBox();
  const cx = canvasBox.x + canvasBox.width / 2, cy = canvasBox.y + canvasBox.height / 2;
  const camera = async () => (await page.evaluate(() => window.__viewer.stats())).camera;
  const c0 = await camera();
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 150, cy + 20, { steps: 5 });
  await page.mouse.up();
  const c1 = await camera();
  await page.mouse.wheel(0, -600);
  await sleep(300);
  const c2 = await camera();
  const dist = (c) => Math.hypot(c.position[0] - c.target[0], c.position[1] - c.target[1], c.position[2] - c.target[2]);
  check(Math.hypot(...c1.position.map((v, i) => v - c0.position[i])) > 1 && Math.abs(dist(c1) - dist(c0)) < 0.01 * dist(c0),
        'dragging orbits the camera around its target');
  check(dist(c2) < 0.95 * dist(c1), `the wheel zooms in (${dist(c1).toFixed(1)} -> ${dist(c2).toFixed(1)} m)`);

  // A region drawn with the mouse fills the box fields.
  await page.click('#box-draw');
  await page.mouse.move(cx - 80, cy - 40);
  await page.mouse.down();
  await page.mouse.move(cx + 80, cy + 40, { steps: 5 });
  await page.mouse.up();
  const drawnBox = await page.evaluate(() => ['xmin', 'xmax', 'ymin', 'ymax', 'zmin', 'zmax'].map((f) => Number(document.getElementById(`box-${f}`).value)));
  check(drawnBox.every(Number.isFinite) && drawnBox[0] < drawnBox[1] && drawnBox[2] < drawnBox[3] && drawnBox[4] < drawnBox[5],
        `a box drawn on the map fills the region (${drawnBox.map((v) => v.toFixed(1)).join(', ')})`);
  const cameraAfterDraw = await camera();
  check(cameraAfterDraw.position.every((v, i) => Math.abs(v - c2.position[i]) < 1e-6), 'drawing the box does not move the camera');

  // A region typed in, downloaded through the page, read back.
  const kf = (await api('/v1/maps/town/keyframes?bbox=-100000,-100000,100000,100000')).keyframes;
  const centre = [kf[0].pose[3], kf[0].pose[7], kf[0].pose[11]];
  const box = { xmin: centre[0] - 15, xmax: centre[0] + 15, ymin: centre[1] - 15, ymax: centre[1] + 15, zmin: centre[2] - 5, zmax: centre[2] + 10 };
  for (const [k, v] of Object.entries(box)) await page.fill(`#box-${k}`, v.toFixed(2));
  await page.locator('#box-zmax').dispatchEvent('change');
  // An anchored map's PCD comes with its georeferencing sidecar, a second download: wait for both, each by name,
  // so that the sidecar of one click is never taken for the file of the next.
  async function downloadWithSidecar(button, timeout) {
    const named = (suffix) => page.waitForEvent('download', { timeout, predicate: (d) => d.suggestedFilename().endsWith(suffix) });
    const [file, sidecar] = await Promise.all([named('.pcd'), named('.pcd.json'), page.click(button)]);
    const sidecarFile = join(work, sidecar.suggestedFilename());
    await sidecar.saveAs(sidecarFile);
    let georef = null;
    try { georef = JSON.parse(readFileSync(sidecarFile, 'utf8')); } catch (e) { log(`${sidecarFile}: ${e.message}`); }
    return { dl: file, georef };
  }
  const { dl, georef: regionGeoref } = await downloadWithSidecar('#box-download', 60_000);
  check(regionGeoref && typeof regionGeoref === 'object', `the region download comes with its georeferencing sidecar (${dl.suggestedFilename()}.json)`);
  const file = join(work, 'region.pcd');
  await dl.saveAs(file);
  const { pcd, bytes } = readPcd(file);
  check(pcd && pcd.points > 100, `the region download is a PCD (${dl.suggestedFilename()}, ${pcd?.points} points, ${bytes} bytes)`);
  if (pcd) {
    let outside = 0;
    const tol = 0.01;
    for (let i = 0; i < pcd.points; ++i) {
      const [x, y, z] = pcd.positions.subarray(3 * i, 3 * i + 3);
      if (x < box.xmin - tol || x > box.xmax + tol || y < box.ymin - tol || y > box.ymax + tol || z < box.zmin - tol || z > box.zmax + tol) outside += 1;
    }
    check(outside === 0, `every region point is inside the box (${outside} outside)`);
  }

  // The whole map, as the Exports section downloads it (PCD, map frame).
  const { dl: full } = await downloadWithSidecar('#export-map', 120_000);
  await full.saveAs(join(work, 'map.pcd'));
  const whole = readPcd(join(work, 'map.pcd'));
  check(whole.pcd && whole.pcd.points > (pcd?.points ?? 0), `the map download is a PCD with more points than the region (${whole.pcd?.points})`);
  // The server's PCD (PCL's binary_compressed writer) as three.js's own PCDLoader reads it: the same points.
  const { PCDLoader } = await import(pathToFileURL(join(webDir, 'node_modules', 'three', 'examples', 'jsm', 'loaders', 'PCDLoader.js')).href);
  const mapBytes = readFileSync(join(work, 'map.pcd'));
  const theirs = new PCDLoader().parse(mapBytes.buffer.slice(mapBytes.byteOffset, mapBytes.byteOffset + mapBytes.length)).geometry.getAttribute('position').array;
  check(whole.pcd && theirs.length === whole.pcd.positions.length && theirs.every((v, i) => v === whole.pcd.positions[i]),
        'three.js PCDLoader reads the same map points');

  // The accuracy report of a session with ground truth.
  await page.click(`#sessions li[data-session="${session.id}"]`);
  const reportShown = await until('the accuracy report', () => page.evaluate(() => {
    const panel = document.getElementById('report');
    const imgs = [...panel.querySelectorAll('img')];
    return !panel.hidden && panel.querySelectorAll('tr').length > 3 && imgs.length > 0 && imgs.every((i) => i.complete && i.naturalWidth > 0)
      ? { rows: panel.querySelectorAll('tr').length, plots: imgs.length, text: panel.innerText } : null;
  }), 30_000).catch((e) => { log(e.message); return null; });
  check(reportShown, `the accuracy report shows (${reportShown?.rows} rows, ${reportShown?.plots} plots)`);
  await until('the session view', async () => (await page.evaluate(() => window.__viewer.stats())).in_flight === 0, 30_000);
  await sleep(500);
  if (args.screenshot) {
    await page.screenshot({ path: args.screenshot });
    log(`screenshot ${args.screenshot}`);
  }

  // A second session of the same map: listed, and both trajectories drawn once the whole map is shown.
  const second = spawn(args.artslam, ['upload', drive, '--server', url, '--map', 'town', '--session', 'drive2', '--no-truth', '--keep-raw', '--wait'],
                       { env, stdio: ['ignore', 'ignore', 'pipe'] });
  children.push(second);
  const secondDone = new Promise((r) => second.on('exit', (code) => r(code)));
  await until('two sessions listed', () => page.locator('#sessions li[data-session]').count().then((n) => n === 2), 60_000);
  check(await secondDone === 0, 'a second session uploaded');
  await page.click(`#sessions li[data-session="${session.id}"]`);  // deselect: the whole map
  const both = await until('both trajectories', async () => {
    const s = await page.evaluate(() => window.__viewer.stats());
    return s.session === null && s.trajectories === 2 && s.sessions.every((x) => x.state === 'done') && s.in_flight === 0 ? s : null;
  }, Math.max(120_000, 1000 * frames), 250).catch((e) => { log(e.message); return null; });
  check(both, `the map shows both sessions' trajectories (${both?.trajectories}) and keyframes (${both?.keyframes})`);

  // Reprocess and delete from the page: each button asks first (a prompt, a confirmation).
  const status = async (path) => (await fetch(url + path, { headers: { Authorization: `Bearer ${token}` } })).status;
  const mapId = (await page.evaluate(() => window.__viewer.stats())).map;
  const other = (await api(`/v1/maps/${mapId}/sessions`)).sessions.find((x) => x.id !== session.id);
  const dialogs = [];
  let answer = true;  // the next dialog's answer: a string for a prompt, true to accept, false to cancel
  page.on('dialog', async (d) => {
    dialogs.push({ type: d.type(), message: d.message() });
    if (answer === false) await d.dismiss(); else await d.accept(typeof answer === 'string' ? answer : undefined);
  });
  const sessionButton = (id, action) => `#sessions li[data-session="${id}"] button[data-action=${action}]`;
  check(other && other.loops > 0, `the second session closed loops (${other?.loops})`);
  // The second session of the map is placed in the first's (issue 17) and lists its loops to it.
  check(other?.placement?.method === 'lidar' && other.placement.map_session_id === session.id && other.cross_session_loops > 0,
    `the second session is placed in the first's map (${JSON.stringify(other?.placement)}, ${other?.cross_session_loops} loops across)`);
  const across = (await api(`/v1/maps/${mapId}/loops?session=${other.id}`)).loops.filter((l) => l.from_session_id === session.id);
  check(across.length === other.cross_session_loops, `the map's loops list those across sessions (${across.length})`);
  // Its joining asked for a map-level optimisation, run by the server's workers: the first session is refined as a new
  // version of its trajectory, the version it was mapped with still downloadable.
  const optimizations = await until('the map-level optimisation', async () => {
    const o = (await api(`/v1/maps/${mapId}/optimizations`)).optimizations;
    return o.length > 0 && o.every((x) => x.state !== 'pending') ? o : null;
  }, 60_000, 250).catch(() => null);
  check(optimizations?.[0]?.state === 'done' && optimizations[0].session_id === other.id && optimizations[0].sessions === 2,
    `the second session's joining refined the map (${JSON.stringify(optimizations?.[0])})`);
  const refined = await api(`/v1/maps/${mapId}/sessions/${session.id}`);
  const v0 = await fetch(url + `/v1/maps/${mapId}/sessions/${session.id}/trajectory?version=0`,
                         { headers: { Authorization: `Bearer ${token}` } });
  const v0lines = v0.status === 200 ? (await v0.text()).trim().split('\n').length : 0;
  check(refined.trajectory_version >= 1 && v0lines === refined.scans_processed,
    `the first session is at trajectory version ${refined.trajectory_version}; version 0 has ${v0lines} poses`);
  answer = '{loop: {enabled: false}}';
  await page.click(sessionButton(other.id, 'reprocess'));
  check(dialogs.at(-1)?.type === 'prompt' && dialogs.at(-1).message.includes('drive2'), 'reprocess asks first, naming the session');
  const again = await until('the session mapped again without loops', async () => {
    const s = await api(`/v1/maps/${mapId}/sessions/${other.id}`);
    return s.state === 'done' && s.loops === 0 ? s : null;
  }, Math.max(120_000, 1000 * frames), 250).catch((e) => { log(e.message); return null; });
  check(again, `reprocessed from the page with the overlay: ${again?.keyframes} keyframes, ${again?.loops} loops`);
  answer = false;
  deleting = true;
  await page.click(sessionButton(other.id, 'delete'));
  await sleep(1500);
  check(dialogs.at(-1)?.type === 'confirm' && dialogs.at(-1).message.includes('drive2') &&
        await status(`/v1/maps/${mapId}/sessions/${other.id}`) === 200, 'delete asks first; cancelled, the session stays');
  answer = true;
  await page.click(sessionButton(other.id, 'delete'));
  const gone = await until('one session left in the list', () => page.locator('#sessions li[data-session]').count().then((n) => n === 1), 30_000)
    .catch(() => false);
  check(gone && await status(`/v1/maps/${mapId}/sessions/${other.id}`) === 404, 'delete confirmed: the session is gone from the page and the server');
  await page.click(`#maps li[data-map="${mapId}"] button[data-action=delete]`);
  const noMaps = await until('no maps left', () => page.locator('#maps li[data-map]').count().then((n) => n === 0), 30_000).catch(() => false);
  check(noMaps && dialogs.at(-1)?.message.includes('town') && (await api('/v1/maps')).maps.length === 0 &&
        await page.locator('#sessions li[data-session]').count() === 0, 'the map deleted from the page: no map, no session left');
  const said = await page.evaluate(() => ({ text: document.getElementById('message').textContent,
                                            error: document.getElementById('message').classList.contains('error') }));
  check(!said.error && /map town deleted/.test(said.text), `the page says what it did, no error ("${said.text}")`);

  check(consoleErrors.length === 0, `no errors in the page${consoleErrors.length ? `: ${consoleErrors.slice(0, 3).join(' | ')}` : ''}`);
} catch (e) {
  console.error(e);
  failures += 1;
  if (serverErr) console.error(`--- server log (tail)\n${serverErr.split('\n').slice(-20).join('\n')}`);
} finally {
  await cleanUp();
}
console.log(failures ? `viewer_e2e: ${failures} checks failed` : 'viewer_e2e: all checks passed');
process.exit(failures ? 1 : 0);
