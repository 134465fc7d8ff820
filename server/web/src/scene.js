// The 3D view: a three.js renderer drawing on demand (nothing is drawn while nothing changes), a camera
// with z up (the map frame is ENU) and orbit/pan/zoom controls.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export const BACKGROUND = 0x101318;

export class View {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BACKGROUND, 1);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(55, 1, 0.5, 20000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-60, -60, 60);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.screenSpacePanning = false;  // pan over the ground plane
    this.controls.maxPolarAngle = Math.PI * 0.495;
    this.controls.addEventListener('change', () => this.requestRender());
    this.onBeforeRender = [];  // callbacks (camera moved: choose levels of detail)
    this.frames = 0;
    this.pending = false;
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const w = this.canvas.clientWidth || 1, h = this.canvas.clientHeight || 1;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => this.renderNow());
  }

  renderNow() {
    this.pending = false;
    for (const f of this.onBeforeRender) f(this.camera);
    this.renderer.render(this.scene, this.camera);
    this.frames += 1;
  }

  // Looks at a map-frame box from the south-west, high enough to see all of it.
  frame(box) {
    const c = new THREE.Vector3((box.min[0] + box.max[0]) / 2, (box.min[1] + box.max[1]) / 2, box.min[2]);
    const size = Math.max(box.max[0] - box.min[0], box.max[1] - box.min[1], 20);
    this.controls.target.copy(c);
    this.camera.position.set(c.x - 0.28 * size, c.y - 0.44 * size, c.z + 0.6 * size);
    this.camera.far = Math.max(20000, 6 * size);
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.requestRender();
  }

  // Height on screen of one metre at distance d, in pixels (for level-of-detail choices).
  pixelsPerMetreAt(distance) {
    const h = this.renderer.domElement.height;
    return h / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov) / 2) * Math.max(distance, 1e-3));
  }

  // Where the mouse ray meets the horizontal plane z = height (map frame), or null.
  groundPoint(event, height) {
    const r = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - r.left) / r.width) * 2 - 1, -((event.clientY - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hit = new THREE.Vector3();
    return ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 0, 1), -height), hit) ? hit : null;
  }
}
