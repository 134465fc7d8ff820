// The viewer's only way to the server: the public /v1 API (docs/api.md) with the bearer token the user
// typed once (kept in localStorage). Errors carry the server's {error, detail} so the page can show them.

const TOKEN_KEY = 'artslam.token';

export class ApiError extends Error {
  constructor(status, code, detail, path) {
    super(`${path}: ${status} ${code}${detail ? ` — ${detail}` : ''}`);
    this.status = status;
    this.code = code;
    this.detail = detail;
  }
}

export function storedToken() {
  try { return localStorage.getItem(TOKEN_KEY) || ''; } catch { return ''; }
}

export function storeToken(token) {
  try {
    if (token) localStorage.setItem(TOKEN_KEY, token); else localStorage.removeItem(TOKEN_KEY);
  } catch { /* private mode: the token lives for this page only */ }
}

export class Api {
  constructor(token = storedToken()) { this.token = token; }

  setToken(token) {
    this.token = token;
    storeToken(token);
  }

  // `body`: sent as JSON.
  async request(path, { method = 'GET', accept, body } = {}) {
    const headers = {};
    if (this.token) headers.Authorization = `Bearer ${this.token}`;
    if (accept) headers.Accept = accept;
    const init = { method, headers, cache: 'no-store' };
    if (body !== undefined) {
      headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
    let res;
    try {
      res = await fetch(path, init);
    } catch (e) {
      throw new ApiError(0, 'network', `the server did not answer (${e.message})`, path);
    }
    if (!res.ok) {
      let code = res.statusText, detail = '';
      try {
        const body = await res.json();
        code = body.error || code;
        detail = body.detail || '';
      } catch { /* not JSON */ }
      throw new ApiError(res.status, code, detail, path);
    }
    return res;
  }

  async json(path) { return (await this.request(path)).json(); }
  async text(path) { return (await this.request(path)).text(); }
  async bytes(path) {
    const res = await this.request(path);
    return { buffer: await res.arrayBuffer(), headers: res.headers };
  }

  // A file answer: its bytes as a Blob, the name the server offers and its headers.
  async file(path) {
    const res = await this.request(path);
    const disposition = res.headers.get('Content-Disposition') || '';
    const m = /filename="([^"]+)"/.exec(disposition);
    return { blob: await res.blob(), filename: m ? m[1] : 'download', headers: res.headers };
  }
}

// Path pieces: ids and names are URL-safe already ([A-Za-z0-9._-]), but encode anyway.
export const seg = (s) => encodeURIComponent(String(s));

export function boxParam(b) {
  const n = (v) => Number(v.toFixed(3));
  return `${n(b.min[0])},${n(b.min[1])},${n(b.min[2])},${n(b.max[0])},${n(b.max[1])},${n(b.max[2])}`;
}
