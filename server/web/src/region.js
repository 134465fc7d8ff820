// The region box: typed into six fields or dragged out on the map (on the plane at the view's target
// height), drawn as a wireframe, and sent as the `bbox` of a region export.
import * as THREE from 'three';

const FIELDS = ['xmin', 'ymin', 'zmin', 'xmax', 'ymax', 'zmax'];

export class RegionBox {
  constructor(view, inputs, onChange) {
    this.view = view;
    this.inputs = inputs;  // { xmin: <input>, ... }
    this.onChange = onChange;
    this.box = null;       // { min: [3], max: [3] }
    this.zRange = [-50, 50];
    this.helper = new THREE.Box3Helper(new THREE.Box3(), 0x7fff7f);
    this.helper.visible = false;
    view.scene.add(this.helper);
    for (const f of FIELDS) inputs[f].addEventListener('change', () => this.fromInputs());
    this.drawing = false;
    this.start = null;
    const canvas = view.canvas;
    canvas.addEventListener('pointerdown', (e) => this.pointerDown(e), true);
    canvas.addEventListener('pointermove', (e) => this.pointerMove(e), true);
    canvas.addEventListener('pointerup', (e) => this.pointerUp(e), true);
  }

  // The map's height range: the default z limits of a drawn box.
  setZRange(lo, hi) { this.zRange = [lo, hi]; }

  startDrawing() {
    this.drawing = true;
    this.view.controls.enabled = false;
    this.view.canvas.style.cursor = 'crosshair';
  }

  stopDrawing() {
    this.drawing = false;
    this.start = null;
    this.view.controls.enabled = true;
    this.view.canvas.style.cursor = '';
  }

  pointerDown(e) {
    if (!this.drawing || e.button !== 0) return;
    e.stopPropagation();
    this.start = this.view.groundPoint(e, this.view.controls.target.z);
  }

  pointerMove(e) {
    if (!this.drawing || !this.start) return;
    e.stopPropagation();
    const p = this.view.groundPoint(e, this.view.controls.target.z);
    if (p) this.set(this.cornersBox(this.start, p));
  }

  pointerUp(e) {
    if (!this.drawing || !this.start) return;
    e.stopPropagation();
    const p = this.view.groundPoint(e, this.view.controls.target.z);
    if (p && Math.abs(p.x - this.start.x) > 0.1 && Math.abs(p.y - this.start.y) > 0.1) this.set(this.cornersBox(this.start, p));
    this.stopDrawing();
    this.onDrawn?.();
  }

  cornersBox(a, b) {
    return { min: [Math.min(a.x, b.x), Math.min(a.y, b.y), this.zRange[0]], max: [Math.max(a.x, b.x), Math.max(a.y, b.y), this.zRange[1]] };
  }

  fromInputs() {
    const v = FIELDS.map((f) => this.inputs[f].value.trim());
    if (v.some((s) => s === '')) return;  // still typing
    const n = v.map(Number);
    this.set({ min: n.slice(0, 3), max: n.slice(3, 6) }, false);
  }

  // What is wrong with the box, or '' (the server checks again; this only saves a round trip).
  problem() {
    if (!this.box) return 'no region: type its limits or draw it on the map';
    const { min, max } = this.box;
    if (![...min, ...max].every(Number.isFinite)) return 'the region has a limit that is not a number';
    for (let k = 0; k < 3; ++k)
      if (!(min[k] < max[k])) return `the region's ${'xyz'[k]} min (${min[k]}) must be below its max (${max[k]})`;
    return '';
  }

  set(box, writeInputs = true) {
    this.box = box;
    if (writeInputs)
      FIELDS.forEach((f, i) => { this.inputs[f].value = (i < 3 ? box.min[i] : box.max[i - 3]).toFixed(2); });
    if (this.problem()) {
      this.helper.visible = false;
    } else {
      this.helper.box.min.fromArray(box.min);
      this.helper.box.max.fromArray(box.max);
      this.helper.visible = true;
    }
    this.onChange?.(box);
    this.view.requestRender();
  }

  clear() {
    this.box = null;
    for (const f of FIELDS) this.inputs[f].value = '';
    this.helper.visible = false;
    this.view.requestRender();
  }
}
