// Unit tests of the viewer's plain-JavaScript parts with known answers (node --test; no browser):
// the PCD reader (ascii, binary, binary_compressed with LZF), colour ranges, TUM parsing, report tables.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { robustRange, turbo } from '../../server/web/src/colour.js';
import { lzfDecompress, parsePcd, PcdError } from '../../server/web/src/pcd.js';
import { flatten } from '../../server/web/src/report.js';
import { tumPositions } from '../../server/web/src/overlays.js';
import { PCDLoader } from '../../server/web/node_modules/three/examples/jsm/loaders/PCDLoader.js';

// three.js's reader on the same bytes: an independent implementation to agree with.
function threeReads(buffer) {
  const g = new PCDLoader().parse(buffer).geometry;
  return { positions: [...g.getAttribute('position').array], intensity: [...(g.getAttribute('intensity')?.array ?? [])] };
}

const header = (data, n, fields = 'x y z intensity') =>
  `# .PCD v0.7\nVERSION 0.7\nFIELDS ${fields}\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH ${n}\nHEIGHT 1\n` +
  `VIEWPOINT 0 0 0 1 0 0 0\nPOINTS ${n}\nDATA ${data}\n`;
const bytesOf = (...parts) => {
  const chunks = parts.map((p) => (typeof p === 'string' ? new TextEncoder().encode(p) : new Uint8Array(p.buffer ?? p)));
  const out = new Uint8Array(chunks.reduce((a, c) => a + c.length, 0));
  let o = 0;
  for (const c of chunks) { out.set(c, o); o += c.length; }
  return out.buffer;
};

test('an ascii PCD gives its points and intensities', () => {
  const pcd = parsePcd(bytesOf(header('ascii', 2) + '1 2 3 0.5\n-4 5.5 6 7\n'));
  assert.equal(pcd.points, 2);
  assert.deepEqual([...pcd.positions], [1, 2, 3, -4, 5.5, 6]);
  assert.deepEqual([...pcd.intensity], [0.5, 7]);
  assert.deepEqual(threeReads(bytesOf(header('ascii', 2) + '1 2 3 0.5\n-4 5.5 6 7\n')), { positions: [...pcd.positions], intensity: [...pcd.intensity] });
});

test('a binary PCD is read point by point, little-endian', () => {
  const body = new Float32Array([1.5, -2, 3, 10, 4, 5, -6.25, 20]);
  const pcd = parsePcd(bytesOf(header('binary', 2), body));
  assert.deepEqual([...pcd.positions], [1.5, -2, 3, 4, 5, -6.25]);
  assert.deepEqual([...pcd.intensity], [10, 20]);
  assert.deepEqual(threeReads(bytesOf(header('binary', 2), body)), { positions: [...pcd.positions], intensity: [...pcd.intensity] });
});

test('a truncated binary PCD is refused with the sizes', () => {
  const body = new Float32Array([1, 2, 3, 4, 5, 6]);  // 1.5 points of 16 bytes
  assert.throws(() => parsePcd(bytesOf(header('binary', 2), body)), (e) => e instanceof PcdError && /24 bytes.*needs 32/.test(e.message));
});

test('a header without FIELDS or DATA is refused by name', () => {
  assert.throws(() => parsePcd(bytesOf('VERSION 0.7\nPOINTS 1\nDATA ascii\n1 2 3\n')), /FIELDS/);
  assert.throws(() => parsePcd(bytesOf('VERSION 0.7\nFIELDS x y z\n')), /DATA/);
});

test('LZF: literals and an overlapping back reference (the format by hand)', () => {
  // "abc" as a literal run (ctrl 2 = 3 bytes), then 6 bytes from 3 back: ctrl (6-2)<<5 | 0, offset byte 2.
  const out = lzfDecompress(new Uint8Array([2, 97, 98, 99, 4 << 5, 2]), 9);
  assert.equal(new TextDecoder().decode(out), 'abcabcabc');
  // A long reference: length 7 + extra byte 3 + 2 = 12 copies of one byte.
  const long = lzfDecompress(new Uint8Array([0, 120, 7 << 5, 3, 0]), 13);
  assert.equal(new TextDecoder().decode(long), 'x'.repeat(13));
  assert.throws(() => lzfDecompress(new Uint8Array([4 << 5, 9]), 6), /corrupt/);
  assert.throws(() => lzfDecompress(new Uint8Array([2, 97, 98, 99]), 5), /unpacks to 3/);
});

test('a binary_compressed PCD is read field by field', () => {
  // Two points stored as x x y y z z i i (SoA), LZF-coded as one literal run of 32 bytes (ctrl 31).
  const soa = new Float32Array([1, 4, 2, 5, 3, 6, 7, 8]);
  const raw = new Uint8Array(soa.buffer);
  const lzf = new Uint8Array(1 + raw.length);
  lzf[0] = 31;
  lzf.set(raw, 1);
  const sizes = new Uint32Array([lzf.length, raw.length]);
  const pcd = parsePcd(bytesOf(header('binary_compressed', 2), sizes, lzf));
  assert.deepEqual([...pcd.positions], [1, 2, 3, 4, 5, 6]);
  assert.deepEqual([...pcd.intensity], [7, 8]);
  assert.deepEqual(threeReads(bytesOf(header('binary_compressed', 2), sizes, lzf)), { positions: [...pcd.positions], intensity: [...pcd.intensity] });
});

test('colour ranges ignore the outer 2 % on each side', () => {
  const v = new Float32Array(1000).map((_, i) => i);
  v[0] = -1e6;
  v[999] = 1e6;
  const [lo, hi] = robustRange(v);
  assert.ok(lo >= 15 && lo <= 25, `lo ${lo}`);
  assert.ok(hi >= 975 && hi <= 985, `hi ${hi}`);
  // Every third value from offset 2 (the z of xyz triples).
  const xyz = new Float32Array(300).map((_, i) => (i % 3 === 2 ? 5 + (i - 2) / 3 : 1e9));
  const [zlo, zhi] = robustRange(xyz, 3, 2);
  assert.ok(zlo >= 5 && zhi <= 105 && zhi > zlo);
  const c = new Float32Array(6);
  turbo(0.15, c, 0);
  turbo(0.95, c, 3);
  assert.ok(c[2] > c[0], 'the low end is blue-violet');
  assert.ok(c[3] > c[5], 'the high end is red');
});

test('TUM lines give positions; comments and short lines are skipped', () => {
  const p = tumPositions('# stamp x y z qx qy qz qw\n0 1 2 3 0 0 0 1\n\n0.1 4 5 6 0 0 0 1\nbad\n');
  assert.deepEqual([...p], [1, 2, 3, 4, 5, 6]);
});

test('report tables flatten nested numbers', () => {
  assert.deepEqual(flatten({ ate: { rmse_m: 0.12, n: 3 }, name: 'x', list: [1, 2] }), [['ate rmse m', 0.12], ['ate n', 3], ['name', 'x']]);
});
