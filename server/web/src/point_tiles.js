// A map's points, streamed by region with levels of detail: a quadtree over the map frame where a node
// at level L is a square of kTileSize·2^L metres fetched at kVoxel·2^L metres through the region query
// API (GET /v1/maps/{map}/points?bbox=…&voxel=…). Each frame the tree is cut where a node's voxel would
// cover fewer than `detail` pixels; chosen nodes not yet loaded are fetched (coarse first, nearest
// first, a few at a time) while their loaded ancestor stands in. Far nodes stay coarse, so a 1 km map
// costs a few hundred thousand points on screen, whatever its size in the store.
import * as THREE from 'three';
import { seg } from './api.js';
import { colourPoints, robustRange } from './colour.js';
import { parsePcd } from './pcd.js';

const kTileSize = 25.6;  // m, level 0
const kVoxel = 0.1;      // m, level 0 (the server's default map voxel: nothing finer to show)
const kMaxInFlight = 2;
const kOverviewLevel = 4;  // 410 m squares at 1.6 m: loaded first, all of them
const kPointBudget = 6_000_000;  // points kept in memory before the least recently drawn are dropped
const kCellBias = 1 << 20;       // cell indices as one number: (ix + bias) · 2^21 + (iy + bias)

const kMoved = 0.05;              // m: a keyframe whose bounds moved more than this is redrawn
const cellKey = (ix, iy) => (ix + kCellBias) * 2 ** 21 + (iy + kCellBias);

const keyframeIndex = (keyframes) => new Map(keyframes.map((k) => [`${k.session_id}/${k.id}`, k.bounds]));
const boundsMoved = (a, b) => [0, 1, 2].some((i) => Math.abs(a.min[i] - b.min[i]) > kMoved || Math.abs(a.max[i] - b.max[i]) > kMoved);

// The map-frame box holding every keyframe's bounds, or null.
export function keyframeBounds(keyframes) {
  if (!keyframes.length) return null;
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (const k of keyframes)
    for (let i = 0; i < 3; ++i) {
      min[i] = Math.min(min[i], k.bounds.min[i]);
      max[i] = Math.max(max[i], k.bounds.max[i]);
    }
  return { min, max };
}

export class PointTiles {
  constructor(view, api) {
    this.view = view;
    this.api = api;
    this.group = new THREE.Group();
    view.scene.add(this.group);
    this.material = new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true });
    this.detail = 1.5;
    this.colourMode = 'height';
    this.ranges = null;  // { height: [lo, hi], intensity: [lo, hi] }, from the first node loaded
    this.nodes = new Map();  // "L/ix/iy" -> node
    this.inFlight = 0;
    this.map = null;
    this.loadedPoints = 0;
    this.requests = 0;
    this.bytes = 0;
    this.errors = 0;
    this.lastError = null;
    view.onBeforeRender.push((camera) => this.update(camera));
  }

  // A map (id) and its keyframes as GET /keyframes lists them (their bounds tell where points are);
  // `session` limits the points to one session.
  setMap(map, keyframes, session = null) {
    this.clear();
    this.map = map;
    this.session = session;
    this.known = keyframeIndex(keyframes);
    this.setOccupancy(keyframeBounds(keyframes), keyframes.map((k) => k.bounds));
  }

  // The map changed (new keyframes, re-optimised or removed ones): what is drawn stays, and the nodes
  // whose squares meet a changed keyframe's old or new bounds are fetched again.
  refresh(keyframes) {
    const now = keyframeIndex(keyframes);
    const dirty = [];
    for (const [key, b] of now) {
      const old = this.known.get(key);
      if (!old) dirty.push(b);
      else if (boundsMoved(old, b)) dirty.push(old, b);
    }
    for (const [key, b] of this.known) if (!now.has(key)) dirty.push(b);
    this.known = now;
    this.setOccupancy(keyframeBounds(keyframes), keyframes.map((k) => k.bounds));
    if (!dirty.length) return;
    for (const n of this.nodes.values())
      if (n.state !== 'empty' && dirty.some((b) => b.min[0] <= n.max[0] && b.max[0] >= n.min[0] && b.min[1] <= n.max[1] && b.max[1] >= n.min[1]))
        n.stale = true;
    this.view.requestRender();
  }

  setOccupancy(bounds, keyframeBounds) {
    this.bounds = bounds;
    this.occupied = [];  // per level, a Set of cell keys
    if (!bounds) { this.top = -1; return; }
    const span = Math.max(bounds.max[0] - bounds.min[0], bounds.max[1] - bounds.min[1], kTileSize);
    this.top = Math.max(0, Math.ceil(Math.log2(span / kTileSize)) + 1);
    for (let l = 0; l <= this.top; ++l) this.occupied.push(new Set());
    for (const b of keyframeBounds) {
      for (let l = 0; l <= this.top; ++l) {
        const size = kTileSize * 2 ** l;
        const x0 = Math.floor(b.min[0] / size), x1 = Math.floor(b.max[0] / size);
        const y0 = Math.floor(b.min[1] / size), y1 = Math.floor(b.max[1] / size);
        for (let ix = x0; ix <= x1; ++ix) for (let iy = y0; iy <= y1; ++iy) this.occupied[l].add(cellKey(ix, iy));
      }
    }
  }

  clear() {
    for (const n of this.nodes.values()) this.dispose(n);
    this.nodes.clear();
    this.loadedPoints = 0;
    this.ranges = null;
    this.rangeSample = null;
    this.rangeNodes = 0;
  }

  setDetail(pixels) { this.detail = pixels; this.view.requestRender(); }
  setPointSize(px) { this.material.size = px; this.view.requestRender(); }
  setColourMode(mode) {
    this.colourMode = mode;
    for (const n of this.nodes.values()) if (n.points) this.colour(n);
    this.view.requestRender();
  }
  setVisible(on) { this.group.visible = on; this.view.requestRender(); }

  node(l, ix, iy) {
    const key = `${l}/${ix}/${iy}`;
    let n = this.nodes.get(key);
    if (!n) {
      const size = kTileSize * 2 ** l;
      n = { key, l, ix, iy, size, voxel: kVoxel * 2 ** l, min: [ix * size, iy * size], max: [(ix + 1) * size, (iy + 1) * size],
            state: 'empty', stale: false, points: null, count: 0, lastUsed: 0 };
      this.nodes.set(key, n);
    }
    return n;
  }

  // Chooses the nodes to draw for this camera, draws them (or their loaded ancestors) and fetches.
  update(camera) {
    if (!this.map || this.top < 0) return;
    const frustum = new THREE.Frustum().setFromProjectionMatrix(
      new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse));
    const zmin = this.bounds.min[2] - 5, zmax = this.bounds.max[2] + 5;
    const chosen = [];
    const size = kTileSize * 2 ** this.top;
    const rx0 = Math.floor(this.bounds.min[0] / size), rx1 = Math.floor(this.bounds.max[0] / size);
    const ry0 = Math.floor(this.bounds.min[1] / size), ry1 = Math.floor(this.bounds.max[1] / size);
    const box = new THREE.Box3();
    const visit = (l, ix, iy) => {
      if (!this.occupied[l].has(cellKey(ix, iy))) return;
      const s = kTileSize * 2 ** l;
      box.min.set(ix * s, iy * s, zmin);
      box.max.set((ix + 1) * s, (iy + 1) * s, zmax);
      if (!frustum.intersectsBox(box)) return;
      const distance = box.distanceToPoint(camera.position);
      const pixels = kVoxel * 2 ** l * this.view.pixelsPerMetreAt(distance);
      if (l > 0 && pixels > this.detail) {
        for (const [dx, dy] of [[0, 0], [1, 0], [0, 1], [1, 1]]) visit(l - 1, 2 * ix + dx, 2 * iy + dy);
        return;
      }
      chosen.push({ n: this.node(l, ix, iy), distance });
    };
    for (let ix = rx0; ix <= rx1; ++ix) for (let iy = ry0; iy <= ry1; ++iy) visit(this.top, ix, iy);

    const now = performance.now();
    const drawn = new Set();
    for (const { n } of chosen) {
      const d = this.loadedSelfOrAncestor(n);
      if (d) drawn.add(d);
    }
    for (const n of this.nodes.values()) {
      if (!n.points) continue;
      n.points.visible = drawn.has(n);
      if (n.points.visible) n.lastUsed = now;
    }
    this.chosen = chosen.length;
    this.drawnPoints = 0;
    for (const d of drawn) this.drawnPoints += d.count;

    // Fetch: the overview first (every occupied node of kOverviewLevel: the stand-in everywhere and the
    // colour range), then missing before stale, coarse before fine, near before far.
    const due = (n) => (n.state === 'empty' || (n.stale && n.state === 'loaded')) && !(n.retryAt > now);
    const overview = this.overviewNodes().filter(due).map((n) => ({ n, distance: 0 }));
    const wanted = overview.concat(chosen.filter(({ n }) => due(n)));
    wanted.sort((a, b) => (a.n.state === 'empty') !== (b.n.state === 'empty') ? (a.n.state === 'empty' ? -1 : 1)
                        : b.n.l - a.n.l || a.distance - b.distance);
    for (const { n } of wanted) {
      if (this.inFlight >= kMaxInFlight) break;
      if (n.state !== 'loading') this.load(n);
    }
    this.evict(drawn);
  }

  overviewNodes() {
    const l = Math.min(this.top, kOverviewLevel);
    if (this.overviewFor !== this.occupied) {  // recomputed when the occupancy changes
      this.overviewFor = this.occupied;
      this.overview = [...this.occupied[l]].map((key) => {
        const ix = Math.floor(key / 2 ** 21) - kCellBias, iy = (key % 2 ** 21) - kCellBias;
        return this.node(l, ix, iy);
      });
    }
    return this.overview;
  }

  // The node itself when loaded, else its nearest loaded ancestor (levels never created are skipped).
  loadedSelfOrAncestor(n) {
    for (let l = n.l; l <= this.top; ++l) {
      const f = 2 ** (l - n.l);
      const a = this.nodes.get(`${l}/${Math.floor(n.ix / f)}/${Math.floor(n.iy / f)}`);
      if (a && a.state === 'loaded') return a;
    }
    return null;
  }

  async load(n) {
    const wasEmpty = n.state === 'empty';
    n.state = 'loading';
    n.stale = false;  // a change seen while this request runs marks it again
    const map = this.map;
    this.inFlight += 1;
    const box = { min: [n.min[0], n.min[1], -1e6], max: [n.max[0], n.max[1], 1e6] };
    let path = `/v1/maps/${seg(map)}/points?bbox=${box.min[0]},${box.min[1]},${box.max[0]},${box.max[1]}&voxel=${n.voxel}&format=pcd`;
    if (this.session) path += `&session=${seg(this.session)}`;
    try {
      const { buffer } = await this.api.bytes(path);
      this.requests += 1;
      this.bytes += buffer.byteLength;
      if (map !== this.map) return;  // the user moved on
      const pcd = parsePcd(buffer);
      this.install(n, pcd);
    } catch (e) {
      this.errors += 1;
      this.lastError = e;
      n.state = wasEmpty ? 'empty' : 'loaded';
      n.stale = !wasEmpty;
      // Try again later, backing off (1, 2, 4 … 30 s): a failing server is not asked on every frame.
      n.failures = (n.failures || 0) + 1;
      const delay = Math.min(30_000, 1000 * 2 ** (n.failures - 1));
      n.retryAt = performance.now() + delay;
      if (map === this.map) setTimeout(() => this.view.requestRender(), delay);
    } finally {
      this.inFlight -= 1;
      if (map === this.map) this.view.requestRender();
    }
  }

  install(n, pcd) {
    if (n.points) this.dispose(n);
    n.state = 'loaded';
    n.failures = 0;
    n.count = pcd.points;
    if (pcd.points === 0) return;
    if (!this.ranges || (n.l === Math.min(this.top, kOverviewLevel) && this.rangeNodes < 16)) this.updateRanges(n, pcd);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pcd.positions, 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(pcd.points * 3), 3));
    n.intensity = pcd.intensity;
    n.points = new THREE.Points(g, this.material);
    n.points.frustumCulled = false;  // the quadtree culls
    n.points.visible = false;
    this.colour(n);
    this.group.add(n.points);
    this.loadedPoints += n.count;
  }

  // Colour ranges from a sample of the overview nodes' points (all of the map, not the first tile seen).
  updateRanges(n, pcd) {
    this.rangeSample = this.rangeSample || { z: [], i: [] };
    const step = Math.max(1, Math.floor(pcd.points / 4000));
    for (let p = 0; p < pcd.points; p += step) {
      this.rangeSample.z.push(pcd.positions[3 * p + 2]);
      if (pcd.intensity) this.rangeSample.i.push(pcd.intensity[p]);
    }
    this.rangeNodes = (this.rangeNodes || 0) + 1;
    this.ranges = { height: robustRange(this.rangeSample.z), intensity: this.rangeSample.i.length ? robustRange(this.rangeSample.i) : [0, 1] };
    for (const m of this.nodes.values()) if (m.points && m !== n) this.colour(m);
    this.onRanges?.(this.ranges);
  }

  colour(n) {
    const g = n.points.geometry;
    const mode = this.colourMode === 'intensity' && n.intensity ? 'intensity' : 'height';
    colourPoints(g.attributes.position.array, n.intensity, mode, this.ranges[mode], g.attributes.color.array);
    g.attributes.color.needsUpdate = true;
  }

  dispose(n) {
    if (!n.points) return;
    this.group.remove(n.points);
    n.points.geometry.dispose();
    this.loadedPoints -= n.count;
    n.points = null;
  }

  evict(drawn) {
    if (this.loadedPoints <= kPointBudget) return;
    const keep = Math.min(this.top, kOverviewLevel);
    const old = [...this.nodes.values()].filter((n) => n.points && !drawn.has(n) && n.l !== keep).sort((a, b) => a.lastUsed - b.lastUsed);
    for (const n of old) {
      if (this.loadedPoints <= 0.8 * kPointBudget) break;
      this.dispose(n);
      n.state = 'empty';
      n.count = 0;
    }
  }

  stats() {
    let loaded = 0;
    for (const n of this.nodes.values()) if (n.state === 'loaded') loaded += 1;
    return { nodes_loaded: loaded, nodes_chosen: this.chosen || 0, points_loaded: this.loadedPoints,
             points_drawn: this.drawnPoints || 0, requests: this.requests, bytes: this.bytes, in_flight: this.inFlight,
             errors: this.errors };
  }
}
