// The accuracy panel of a session with ground truth: the server's report (GET …/report: core/eval's
// evaluation of the session's trajectory against the truth) as a table, and its SVG plots.
import { seg } from './api.js';

// Flattens {"ate": {"rmse": 0.1}, ...} into [["ate rmse", 0.1], ...], keeping numbers and short texts.
export function flatten(obj, prefix = '', out = []) {
  for (const [k, v] of Object.entries(obj || {})) {
    const name = prefix ? `${prefix} ${k}` : k;
    if (v && typeof v === 'object' && !Array.isArray(v)) flatten(v, name, out);
    else if (typeof v === 'number' || (typeof v === 'string' && v.length < 40)) out.push([name.replace(/_/g, ' '), v]);
  }
  return out;
}

const fmt = (v) => (typeof v !== 'number' ? v : Number.isInteger(v) ? String(v) : Math.abs(v) >= 100 ? v.toFixed(1) : v.toPrecision(4));

export class ReportPanel {
  constructor(api, elements) {
    this.api = api;
    this.el = elements;  // { panel, title, table, plots }
    this.urls = [];
    this.shown = null;
  }

  hide() {
    this.el.panel.hidden = true;
    this.shown = null;
  }

  // Shows `session` of `map` (ids) if it has ground truth; returns false when it has none.
  async show(map, session) {
    if (!session || !session.ground_truth) { this.hide(); return false; }
    const report = await this.api.json(`/v1/maps/${seg(map)}/sessions/${session.id}/report`);
    this.el.title.textContent = `${session.name} · ${report.frames_compared} frames`;
    const rows = flatten(report.evaluation);
    this.el.table.replaceChildren(...rows.map(([k, v]) => {
      const tr = document.createElement('tr');
      const a = document.createElement('td'); a.textContent = k;
      const b = document.createElement('td'); b.className = 'value'; b.textContent = fmt(v);
      tr.append(a, b);
      return tr;
    }));
    for (const u of this.urls) URL.revokeObjectURL(u);
    this.urls = [];
    const images = [];
    for (const name of report.plots || []) {
      const { blob } = await this.api.file(`/v1/maps/${seg(map)}/sessions/${session.id}/report/${seg(name)}`);
      const url = URL.createObjectURL(blob);
      this.urls.push(url);
      const img = document.createElement('img');
      img.alt = name;
      img.src = url;
      images.push(img);
    }
    this.el.plots.replaceChildren(...images);
    this.el.panel.hidden = false;
    this.shown = session.id;
    return true;
  }
}
