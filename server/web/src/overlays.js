// What is drawn over the points: each session's trajectory (a line through every scan's pose), its
// keyframes (dots) and the loop closures between keyframes (segments), all in the map frame.
import * as THREE from 'three';
import { seg } from './api.js';

const SESSION_COLOURS = [0xffd23f, 0x4fa3ff, 0x3fbf7f, 0xff7f50, 0xc080ff, 0x40e0d0, 0xff6fb0, 0xb0b0b0];
export const LOOP_COLOUR = 0xff3fd0;
export const CROSS_LOOP_COLOUR = 0x3fe0ff;  // loops to an earlier session of the map
// The colour of the i-th session of a map's list (the 3D lines and dots, the list and the legend).
export const sessionColour = (i) => SESSION_COLOURS[Math.max(0, i) % SESSION_COLOURS.length];
export const cssColour = (c) => `#${c.toString(16).padStart(6, '0')}`;

// TUM lines "stamp x y z qx qy qz qw" -> Float32Array of positions.
export function tumPositions(text) {
  const out = [];
  for (const line of text.split('\n')) {
    const t = line.trim();
    if (!t || t.startsWith('#')) continue;
    const v = t.split(/\s+/).map(Number);
    if (v.length >= 4 && v.slice(1, 4).every(Number.isFinite)) out.push(v[1], v[2], v[3]);
  }
  return new Float32Array(out);
}

export class Overlays {
  constructor(view, api) {
    this.view = view;
    this.api = api;
    this.trajectories = new THREE.Group();
    this.keyframes = new THREE.Group();
    this.loops = new THREE.Group();
    for (const g of [this.trajectories, this.keyframes, this.loops]) {
      g.renderOrder = 2;
      view.scene.add(g);
    }
    this.counts = { trajectories: 0, trajectory_points: 0, keyframes: 0, loops: 0 };
    this.trajectoryCache = new Map();  // "map/session" -> { signature, positions }
  }

  colourOf(sessionId, sessions) {
    return sessionColour(sessions.findIndex((s) => s.id === sessionId));
  }

  static clearGroup(g) {
    for (const c of [...g.children]) {
      g.remove(c);
      c.geometry.dispose();
      c.material.dispose();
    }
  }

  // Reloads everything of `map` (an id) for `sessions` (the map's session list); `only` limits to one session.
  async load(map, sessions, keyframes, only = null) {
    const shown = only ? sessions.filter((s) => s.id === only) : sessions;
    const lines = await Promise.all(shown.map(async (s) => {
      // A session's poses change while it is processed and when a map-level optimisation refines it (a new
      // trajectory version): its trajectory is fetched again only then.
      const key = `${map}/${s.id}`;
      const signature = `${s.state}:${s.scans_processed}:${s.keyframes}:${s.loops}:${s.trajectory_version ?? 0}`;
      const cached = this.trajectoryCache.get(key);
      if (cached && cached.signature === signature) return { s, positions: cached.positions };
      let positions;
      try {
        positions = tumPositions(await this.api.text(`/v1/maps/${seg(map)}/sessions/${s.id}/trajectory?format=tum`));
      } catch (e) {
        if (e.status !== 409 && e.status !== 404) throw e;
        positions = new Float32Array(0);  // nothing mapped yet
      }
      this.trajectoryCache.set(key, { signature, positions });
      return { s, positions };
    }));
    let loops = [];
    try {
      const q = only ? `?session=${only}` : '';
      loops = (await this.api.json(`/v1/maps/${seg(map)}/loops${q}`)).loops;
    } catch (e) {
      if (e.status !== 404) throw e;
    }

    Overlays.clearGroup(this.trajectories);
    this.counts.trajectory_points = 0;
    for (const { s, positions } of lines) {
      if (positions.length < 6) continue;
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
      const line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: this.colourOf(s.id, sessions), depthTest: false }));
      line.frustumCulled = false;
      this.trajectories.add(line);
      this.counts.trajectory_points += positions.length / 3;
    }
    this.counts.trajectories = this.trajectories.children.length;

    Overlays.clearGroup(this.keyframes);
    const bySession = new Map();
    for (const k of keyframes) {
      if (only && k.session_id !== only) continue;
      if (!bySession.has(k.session_id)) bySession.set(k.session_id, []);
      bySession.get(k.session_id).push(k.pose[3], k.pose[7], k.pose[11]);  // row-major 4×4: the translation
    }
    for (const [id, xyz] of bySession) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(xyz), 3));
      const dots = new THREE.Points(g, new THREE.PointsMaterial({ color: this.colourOf(id, sessions), size: 6, sizeAttenuation: false, depthTest: false }));
      dots.frustumCulled = false;
      this.keyframes.add(dots);
    }
    this.counts.keyframes = keyframes.length;

    Overlays.clearGroup(this.loops);
    // Loops within a session in one colour, loops to an earlier session of the map (from_session_id) in another.
    for (const [cross, colour] of [[false, LOOP_COLOUR], [true, CROSS_LOOP_COLOUR]]) {
      const some = loops.filter((l) => (l.from_session_id != null) === cross);
      if (!some.length) continue;
      const xyz = new Float32Array(some.length * 6);
      some.forEach((l, i) => { xyz.set(l.from_position, 6 * i); xyz.set(l.to_position, 6 * i + 3); });
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
      const segs = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: colour, depthTest: false }));
      segs.frustumCulled = false;
      this.loops.add(segs);
    }
    this.counts.loops = loops.length;
    this.counts.cross_session_loops = loops.filter((l) => l.from_session_id != null).length;
    this.view.requestRender();
  }

  clear() {
    for (const g of [this.trajectories, this.keyframes, this.loops]) Overlays.clearGroup(g);
    this.trajectoryCache.clear();
    this.counts = { trajectories: 0, trajectory_points: 0, keyframes: 0, loops: 0 };
    this.view.requestRender();
  }
}
