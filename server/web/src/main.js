// The viewer page: maps and sessions with live progress (polled from the API), the selected map's
// points, trajectories, keyframes and loop closures in 3D, region and whole-map downloads, and the
// accuracy report of sessions with ground truth. Deep links: #map=ID[&session=ID].
import { Api, boxParam, seg } from './api.js';
import { cssColour, CROSS_LOOP_COLOUR, LOOP_COLOUR, Overlays, sessionColour } from './overlays.js';
import { keyframeBounds, PointTiles } from './point_tiles.js';
import { RegionBox } from './region.js';
import { ReportPanel } from './report.js';
import { View } from './scene.js';
import { Vector3 } from 'three';

const $ = (id) => document.getElementById(id);
const EVERYWHERE = { min: [-1e7, -1e7, -1e5], max: [1e7, 1e7, 1e5] };
const LIVE_REFRESH_MS = 3000;  // at most this often, the live map's points and overlays are fetched again
const LIVE_BUSY_SHARE = 0.1;  // ... and at most this share of the time (a large map's lists take longer)

const api = new Api();
const view = new View($('canvas'));
const points = new PointTiles(view, api);
const overlays = new Overlays(view, api);
const report = new ReportPanel(api, { panel: $('report'), title: $('report-title'), table: $('report-table'), plots: $('report-plots') });
const region = new RegionBox(view, Object.fromEntries(['xmin', 'ymin', 'zmin', 'xmax', 'ymax', 'zmax'].map((f) => [f, $(`box-${f}`)])));

const state = {
  maps: [],
  map: null,        // the selected map (its view from the API)
  sessions: [],     // the selected map's sessions
  session: null,    // the selected session's id, or null for the whole map
  keyframes: [],
  framed: false,
  lastLoad: 0,
  loadedSignature: '',
  polls: 0,
};

function message(text, error = false) {
  const m = $('message');
  m.textContent = text || '';
  m.classList.toggle('error', error);
}

function showError(e) {
  if (e.status === 401) {
    message('The server needs a token: type it at the top right (it is kept in this browser).', true);
    $('token').focus();
  } else {
    message(e.message, true);
  }
}

// ---- maps and sessions -------------------------------------------------------------------------

function progressOf(s) {
  const total = Math.max(s.expected_scans || 0, s.scans_received, 1);
  return Math.min(1, s.scans_processed / total);
}

function hint(text) {
  const li = document.createElement('li');
  li.className = 'muted small hint';
  li.textContent = text;
  return li;
}

function renderMaps() {
  if (!state.maps.length) {
    $('maps').replaceChildren(hint('No maps yet. Upload a drive: artslam upload DRIVE --server ' + location.origin + ' --map NAME'));
    return;
  }
  $('maps').replaceChildren(...state.maps.map((m) => {
    const li = document.createElement('li');
    li.dataset.map = m.id;
    li.classList.toggle('selected', state.map?.id === m.id);
    li.innerHTML = `<span class="name"></span> <span class="muted small"></span>`;
    li.querySelector('.name').textContent = m.name;
    li.querySelector('.muted').textContent = `${m.sessions} session${m.sessions === 1 ? '' : 's'}` +
      (m.keyframes !== undefined ? ` · ${m.keyframes} keyframes` : '') + (m.origin ? '' : ' · no GPS origin');
    li.append(actions(actionButton('delete', `Delete map ${m.name} and all its sessions`, () => deleteMap(m))));
    li.addEventListener('click', () => selectMap(m.id));
    return li;
  }));
}

function renderSessions() {
  $('map-title').textContent = state.map ? `of ${state.map.name}` : '';
  if (state.map && !state.sessions.length) {
    $('sessions').replaceChildren(hint('No sessions in this map yet.'));
    return;
  }
  $('sessions').replaceChildren(...state.sessions.map((s, i) => {
    const li = document.createElement('li');
    li.dataset.session = s.id;
    li.dataset.state = s.state;
    li.classList.toggle('selected', state.session === s.id);
    const colour = cssColour(sessionColour(i));
    li.innerHTML = `<span class="swatch-dot" style="color:${colour}">●</span> <span class="name"></span>` +
      `<span class="state ${s.state}">${s.state}</span><progress max="1"></progress>` +
      `<div class="muted small detail"></div>`;
    li.querySelector('.name').textContent = s.name;
    li.querySelector('progress').value = progressOf(s);
    const total = s.expected_scans ?? s.scans_received;
    const parts = [`${s.scans_processed}/${total} scans`, `${s.keyframes} keyframes`, `${s.loops} loops`];
    if (s.scans_per_s > 0) parts.push(`${s.scans_per_s.toFixed(1)} scans/s`);
    if (s.cross_session_loops) parts.push(`${s.cross_session_loops} to earlier sessions`);
    if (s.placement?.method === 'lidar') parts.push(`placed at keyframe ${s.placement.keyframe_id} (fitness ${s.placement.fitness.toFixed(3)} m²)`);
    else if (s.placement) parts.push(`map frame by ${s.placement.method}`);
    else if (s.state === 'done') parts.push('own frame (not placed)');
    if (s.trajectory_version) parts.push(`refined by the map graph (trajectory v${s.trajectory_version})`);
    if (s.gps_fixes) parts.push(`${s.gps_fixes} GPS fixes`);
    if (s.ground_truth) parts.push('ground truth');
    if (s.error) parts.push(`error: ${s.error}`);
    li.querySelector('.detail').textContent = parts.join(' · ');
    const settled = s.state === 'done' || s.state === 'failed';
    li.append(actions(
      ...(settled ? [actionButton('reprocess', `Map session ${s.name} again from its raw scans`, () => reprocessSession(s))] : []),
      actionButton('delete', `Delete session ${s.name}`, () => deleteSession(s))));
    li.addEventListener('click', () => selectSession(state.session === s.id ? null : s.id));
    return li;
  }));
}

function renderLegend() {
  const rows = [];
  if (state.sessions.length) rows.push(...state.sessions.map((s, i) =>
    `<span class="swatch" style="background:${cssColour(sessionColour(i))}"></span>${escapeHtml(s.name)}`));
  rows.push(`<span class="swatch" style="background:${cssColour(LOOP_COLOUR)}"></span>loop closures`);
  if (state.sessions.some((s) => s.cross_session_loops))
    rows.push(`<span class="swatch" style="background:${cssColour(CROSS_LOOP_COLOUR)}"></span>loops across sessions`);
  if (points.ranges) {
    const mode = $('colour-by').value;
    const [lo, hi] = points.ranges[mode];
    rows.push(`${mode} ${lo.toFixed(1)} … ${hi.toFixed(1)}${mode === 'height' ? ' m' : ''}`);
  }
  $('legend').innerHTML = rows.join('<br>');
}

const escapeHtml = (s) => s.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));

async function pollMaps() {
  state.maps = (await api.json('/v1/maps')).maps;
  if (!state.map && state.maps.length) {
    const wanted = Number(new URLSearchParams(location.hash.slice(1)).get('map'));
    await selectMap(state.maps.some((m) => m.id === wanted) ? wanted : state.maps[0].id);
  }
  renderMaps();
}

async function pollSessions() {
  if (!state.map) return;
  const map = state.map.id;
  let mapView, list;
  try {
    [mapView, list] = await Promise.all([api.json(`/v1/maps/${map}`), api.json(`/v1/maps/${map}/sessions`)]);
  } catch (e) {
    if (e.status !== 404) throw e;
    if (state.map?.id === map) forgetMap();  // deleted meanwhile
    return;
  }
  if (state.map?.id !== map) return;
  state.map = mapView;
  state.sessions = list.sessions;
  renderSessions();
  renderLegend();
  // Reload the 3D content when the map changed (new keyframes, loops, re-optimised poses), not more
  // often than LIVE_REFRESH_MS, nor for more than LIVE_BUSY_SHARE of the time, while it is being mapped.
  const signature = mapSignature();
  const wait = Math.max(LIVE_REFRESH_MS, (state.loadMs || 0) / LIVE_BUSY_SHARE);
  if (signature !== state.loadedSignature && performance.now() - state.lastLoad > wait) await loadMapContent(false);
}

// What the sessions say of the map's content: when it changes, the 3D content is fetched again.
// A map-level optimisation moves done sessions too: their trajectory version is part of it.
const mapSignature = () => state.sessions.map((s) => `${s.id}:${s.state}:${s.keyframes}:${s.loops}:${s.scans_processed}:${s.trajectory_version ?? 0}`).join('|');

function live() { return state.sessions.some((s) => s.state === 'receiving' || s.state === 'processing'); }

// ---- deleting and reprocessing (a write token; each asks first) --------------------------------

function actionButton(label, title, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.className = 'action small';
  b.dataset.action = label;
  b.textContent = label;
  b.title = title;
  b.addEventListener('click', (e) => { e.stopPropagation(); onClick(); });
  return b;
}

function actions(...buttons) {
  const div = document.createElement('div');
  div.className = 'actions';
  div.append(...buttons);
  return div;
}

async function deleteSession(s) {
  const map = state.map;
  if (!confirm(`Delete session "${s.name}" of map "${map.name}", with its scans, keyframes and pose graph? This cannot be undone.`)) return;
  try {
    await api.request(`/v1/maps/${seg(map.id)}/sessions/${seg(s.id)}`, { method: 'DELETE' });
    message(`session ${s.name} deleted`);
    if (state.session === s.id) {
      state.session = null;
      report.hide();
    }
    await pollSessions();
    await loadMapContent(true);
  } catch (e) {
    showError(e);
  }
}

async function reprocessSession(s) {
  const overlay = prompt(`Map session "${s.name}" again from its raw scans (kept only with keep_raw). ` +
    'Optional SLAM config overlay, YAML on one line, e.g. {loop: {enabled: false}}; empty keeps its config:', '');
  if (overlay === null) return;
  try {
    await api.request(`/v1/maps/${seg(state.map.id)}/sessions/${seg(s.id)}/reprocess`,
                      { method: 'POST', body: overlay.trim() ? { config: overlay } : {} });
    message(`session ${s.name} is being mapped again`);
    await pollSessions();
  } catch (e) {
    showError(e);
  }
}

// The selected map is gone (deleted here or by someone else): nothing of it stays on the page.
function forgetMap() {
  state.map = null;
  state.session = null;
  state.sessions = [];
  points.clear();
  overlays.clear();
  report.hide();
  history.replaceState(null, '', location.pathname);
  renderSessions();
}

async function deleteMap(m) {
  if (!confirm(`Delete map "${m.name}" with its ${m.sessions} session${m.sessions === 1 ? '' : 's'} and all they hold? This cannot be undone.`)) return;
  try {
    await api.request(`/v1/maps/${seg(m.id)}`, { method: 'DELETE' });
    message(`map ${m.name} deleted`);
    if (state.map?.id === m.id) forgetMap();
    await pollMaps();
  } catch (e) {
    showError(e);
  }
}

// ---- the selected map -------------------------------------------------------------------------

async function selectMap(id) {
  state.map = state.maps.find((m) => m.id === id) || { id, name: String(id) };
  state.session = null;
  state.framed = false;
  state.userMoved = false;
  state.loadedSignature = '';
  points.clear();
  overlays.clear();
  report.hide();
  region.clear();
  renderMaps();
  const linked = location.hash;
  history.replaceState(null, '', `#map=${id}`);
  const list = await api.json(`/v1/maps/${id}/sessions`);
  state.sessions = list.sessions;
  const wanted = Number(new URLSearchParams(linked.slice(1)).get('session'));
  if (state.sessions.some((s) => s.id === wanted)) return selectSession(wanted);  // a deep link
  renderSessions();
  await loadMapContent(true);
}

async function selectSession(id) {
  state.session = id;
  history.replaceState(null, '', `#map=${state.map.id}${id ? `&session=${id}` : ''}`);
  renderSessions();
  await loadMapContent(true);
  const s = state.sessions.find((x) => x.id === id);
  try {
    await report.show(state.map.id, s);
  } catch (e) {
    report.hide();
    if (e.status !== 404 && e.status !== 409) showError(e);
  }
}

// Keyframes (their bounds tell the point tiles where points are), then points, trajectories and loops.
// `fresh`: a new map or session filter (drop what is drawn); otherwise a live refresh.
async function loadMapContent(fresh) {
  if (!state.map) return;  // the map went (deleted here or elsewhere) while this was on its way
  const map = state.map.id;
  state.lastLoad = performance.now();
  state.loadedSignature = mapSignature();
  const box = state.map.bounds ? { min: state.map.bounds.min.map((v) => v - 1), max: state.map.bounds.max.map((v) => v + 1) } : EVERYWHERE;
  let q = `/v1/maps/${map}/keyframes?bbox=${boxParam(box)}`;
  if (state.session) q += `&session=${state.session}`;
  const keyframes = (await api.json(q)).keyframes;
  if (state.map?.id !== map) return;
  state.keyframes = keyframes;
  const bounds = keyframeBounds(keyframes);
  if (fresh) points.setMap(map, keyframes, state.session);
  else points.refresh(keyframes);
  if (bounds) {
    region.setZRange(Math.floor(bounds.min[2]), Math.ceil(bounds.max[2]));
    if (!state.framed || !state.userMoved) {  // a live map grows: keep it in view until the user takes over
      view.frame(bounds);
      state.framed = true;
    }
  }
  await overlays.load(map, state.sessions, keyframes, state.session);
  state.loadMs = performance.now() - state.lastLoad;
  updateStats();
  if (report.shown && state.session === report.shown) {
    const s = state.sessions.find((x) => x.id === state.session);
    report.show(map, s).catch(() => {});
  }
}

function updateStats() {
  const s = points.stats();
  $('lod-stats').textContent = `${(s.points_drawn / 1e3).toFixed(0)}k points drawn of ${(s.points_loaded / 1e3).toFixed(0)}k loaded · ` +
    `${s.nodes_chosen} tiles · ${s.requests} requests (${(s.bytes / 1e6).toFixed(1)} MB)`;
  renderLegend();
}

// ---- downloads -------------------------------------------------------------------------------

function save(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

async function download(path, what) {
  message(`preparing ${what}…`);
  try {
    const { blob, filename, headers } = await api.file(path);
    save(blob, filename);
    // A georeferenced PCD is relative to an offset: its sidecar travels in a header; save it beside.
    const georef = headers.get('X-Artslam-Georef');
    if (georef) save(new Blob([georef], { type: 'application/json' }), `${filename}.json`);
    message(`${what}: ${filename} (${(blob.size / 1e6).toFixed(2)} MB)`);
  } catch (e) {
    showError(e);
  }
}

function exportBase() {
  return state.session ? `/v1/maps/${state.map.id}/sessions/${state.session}` : `/v1/maps/${state.map.id}`;
}

$('box-download').addEventListener('click', () => {
  if (!state.map) return message('no map selected', true);
  const problem = region.problem();
  if (problem) return message(problem, true);
  const voxel = Number($('export-voxel').value || 0);
  download(`${exportBase()}/export?format=pcd&crs=${$('export-crs').value}&bbox=${boxParam(region.box)}&voxel=${voxel}`, 'region');
});
$('export-map').addEventListener('click', () => {
  if (!state.map) return message('no map selected', true);
  const format = $('export-format').value;
  const crs = format === 'bt' ? 'enu' : $('export-crs').value;
  download(`${exportBase()}/export?format=${format}&crs=${crs}&voxel=${Number($('export-voxel').value || 0)}`, 'map');
});
$('export-trajectory').addEventListener('click', () => {
  if (!state.map) return message('no map selected', true);
  download(`${exportBase()}/trajectory?format=${$('trajectory-format').value}`, 'trajectory');
});
$('box-draw').addEventListener('click', () => {
  region.startDrawing();
  $('box-draw').classList.add('active');
  message('drag on the map to draw the region');
});
region.onDrawn = () => { $('box-draw').classList.remove('active'); message(''); };
$('box-clear').addEventListener('click', () => region.clear());

// ---- layers and token ----------------------------------------------------------------------

$('show-points').addEventListener('change', (e) => points.setVisible(e.target.checked));
$('show-trajectories').addEventListener('change', (e) => { overlays.trajectories.visible = e.target.checked; view.requestRender(); });
$('show-keyframes').addEventListener('change', (e) => { overlays.keyframes.visible = e.target.checked; view.requestRender(); });
$('show-loops').addEventListener('change', (e) => { overlays.loops.visible = e.target.checked; view.requestRender(); });
$('colour-by').addEventListener('change', (e) => { points.setColourMode(e.target.value); renderLegend(); });
$('point-size').addEventListener('input', (e) => points.setPointSize(Number(e.target.value)));
$('detail').addEventListener('input', (e) => points.setDetail(Number(e.target.value)));
$('report-close').addEventListener('click', () => report.hide());
points.onRanges = () => renderLegend();
view.controls.addEventListener('start', () => { state.userMoved = true; });

$('token').value = api.token;
$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  api.setToken($('token').value.trim());
  message('');
  tick();
});
$('token-forget').addEventListener('click', () => {
  api.setToken('');
  $('token').value = '';
});

// ---- polling ---------------------------------------------------------------------------------

let polling = false;
async function tick() {
  if (polling) return;
  polling = true;
  try {
    const health = await (await fetch('/healthz', { cache: 'no-store' })).json();
    $('server-status').textContent = `${health.status} · ${health.version}`;
    if (state.polls % 5 === 0 || !state.map) await pollMaps();
    await pollSessions();
    state.polls += 1;
    if ($('message').classList.contains('error') && /token|401/.test($('message').textContent)) message('');
  } catch (e) {
    showError(e);
  } finally {
    polling = false;
  }
}

setInterval(() => { if (live() || !state.map || state.polls % 5 === 0) tick(); else state.polls += 1; }, 1000);
setInterval(updateStats, 1000);
tick();

// Main-thread tasks over 50 ms (parsing a large tile, say): what would make the page feel stuck.
const longTasks = [];
try {
  new PerformanceObserver((list) => { for (const e of list.getEntries()) longTasks.push(e.duration); }).observe({ entryTypes: ['longtask'] });
} catch { /* not in every browser */ }

// For the browser tests and for measuring: counts, not controls.
window.__viewer = {
  stats: () => ({ ...points.stats(), ...overlays.counts, frames: view.frames, map: state.map?.id ?? null,
                  camera: { position: view.camera.position.toArray(), target: view.controls.target.toArray() },
                  long_tasks: longTasks.length, longest_task_ms: longTasks.length ? Math.max(...longTasks) : 0,
                  session: state.session, sessions: state.sessions.map((s) => ({ id: s.id, state: s.state, progress: progressOf(s) })) }),
  // Orbits the camera once around its target in `frames` animation frames, each rendered and waited for
  // (a one-pixel read makes the GPU finish); resolves to the mean ms per frame, and the part of it spent
  // in the page's own JavaScript.
  orbit(frames = 120) {
    return new Promise((done) => {
      const target = view.controls.target;
      const offset = view.camera.position.clone().sub(target);
      const axis = new Vector3(0, 0, 1);
      const gl = view.renderer.getContext();
      const pixel = new Uint8Array(4);
      let i = 0, js = 0;
      const t0 = performance.now();
      const step = () => {
        offset.applyAxisAngle(axis, (2 * Math.PI) / frames);
        view.camera.position.copy(target).add(offset);
        view.camera.lookAt(target);
        const t = performance.now();
        view.renderNow();  // the page's own work: level-of-detail choice and the draw calls
        js += performance.now() - t;
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
        if (++i < frames) requestAnimationFrame(step);
        else done({ frame_ms: (performance.now() - t0) / frames, js_ms: js / frames });
      };
      requestAnimationFrame(step);
    });
  },
};
