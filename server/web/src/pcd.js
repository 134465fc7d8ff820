// Reads a PCD (v0.7, DATA ascii, binary or binary_compressed) into typed arrays: what the server's region
// queries and exports send. Not three.js's PCDLoader: that one grows JS arrays value by value and takes
// 2.6× as long (250 vs 97 ms for 522k points in Node), and tiles are read on the page's main thread while
// the user moves; the tests check both give the same points. No DOM, so the browser test reads downloads
// with it in Node.

export class PcdError extends Error {}

// Returns { points, fields, positions: Float32Array(3n), intensity: Float32Array(n) | null, header }.
export function parsePcd(buffer) {
  const bytes = new Uint8Array(buffer);
  const header = {};
  let offset = 0;
  const decoder = new TextDecoder('ascii');
  for (;;) {
    const end = bytes.indexOf(10, offset);
    if (end < 0) throw new PcdError('the PCD header has no DATA line');
    const line = decoder.decode(bytes.subarray(offset, end)).trim();
    offset = end + 1;
    if (!line || line.startsWith('#')) continue;
    const [key, ...values] = line.split(/\s+/);
    header[key] = values;
    if (key === 'DATA') break;
  }
  for (const key of ['FIELDS', 'SIZE', 'TYPE', 'POINTS', 'DATA'])
    if (!header[key]) throw new PcdError(`the PCD header has no ${key} line`);
  const fields = header.FIELDS;
  const sizes = header.SIZE.map(Number);
  const types = header.TYPE;
  const counts = header.COUNT ? header.COUNT.map(Number) : fields.map(() => 1);
  if (sizes.length !== fields.length || types.length !== fields.length || counts.length !== fields.length)
    throw new PcdError('FIELDS, SIZE, TYPE and COUNT differ in length');
  const points = Number(header.POINTS[0]);
  if (!Number.isInteger(points) || points < 0) throw new PcdError(`POINTS '${header.POINTS[0]}' is not a count`);
  const ix = ['x', 'y', 'z'].map((f) => fields.indexOf(f));
  if (ix.some((i) => i < 0)) throw new PcdError('the PCD has no x, y and z fields');
  const ii = fields.indexOf('intensity');
  const positions = new Float32Array(points * 3);
  const intensity = ii >= 0 ? new Float32Array(points) : null;
  const mode = header.DATA[0];

  if (mode === 'binary') {
    const offsets = [];
    let stride = 0;
    for (let f = 0; f < fields.length; ++f) {
      offsets.push(stride);
      stride += sizes[f] * counts[f];
    }
    const need = offset + stride * points;
    if (bytes.length < need)
      throw new PcdError(`the PCD body holds ${bytes.length - offset} bytes, its header needs ${stride * points}`);
    const view = new DataView(buffer, bytes.byteOffset);
    const read = (f, base) => {
      if (types[f] === 'F' && sizes[f] === 4) return view.getFloat32(base + offsets[f], true);
      if (types[f] === 'F' && sizes[f] === 8) return view.getFloat64(base + offsets[f], true);
      if (types[f] === 'U' && sizes[f] === 1) return view.getUint8(base + offsets[f]);
      if (types[f] === 'U' && sizes[f] === 2) return view.getUint16(base + offsets[f], true);
      throw new PcdError(`field ${fields[f]}: type ${types[f]}${sizes[f]} is not read here`);
    };
    for (let p = 0; p < points; ++p) {
      const base = offset + p * stride;
      for (let k = 0; k < 3; ++k) positions[3 * p + k] = read(ix[k], base);
      if (intensity) intensity[p] = read(ii, base);
    }
  } else if (mode === 'binary_compressed') {
    // Two little-endian uint32 (compressed, uncompressed size), then LZF; the data is field by field.
    if (bytes.length < offset + 8) throw new PcdError('the compressed PCD body has no size words');
    const sizes32 = new DataView(buffer, bytes.byteOffset + offset, 8);
    const packed = sizes32.getUint32(0, true), unpacked = sizes32.getUint32(4, true);
    if (bytes.length < offset + 8 + packed)
      throw new PcdError(`the compressed PCD body holds ${bytes.length - offset - 8} bytes, its size word says ${packed}`);
    let stride = 0;
    const starts = [];
    for (let f = 0; f < fields.length; ++f) {
      starts.push(stride * points);
      stride += sizes[f] * counts[f];
    }
    if (unpacked !== stride * points) throw new PcdError(`the compressed PCD unpacks to ${unpacked} bytes, its header needs ${stride * points}`);
    const raw = lzfDecompress(bytes.subarray(offset + 8, offset + 8 + packed), unpacked);
    const view = new DataView(raw.buffer);
    const read = (f, p) => {
      const at = starts[f] + p * sizes[f] * counts[f];
      if (types[f] === 'F' && sizes[f] === 4) return view.getFloat32(at, true);
      if (types[f] === 'F' && sizes[f] === 8) return view.getFloat64(at, true);
      if (types[f] === 'U' && sizes[f] === 1) return view.getUint8(at);
      if (types[f] === 'U' && sizes[f] === 2) return view.getUint16(at, true);
      throw new PcdError(`field ${fields[f]}: type ${types[f]}${sizes[f]} is not read here`);
    };
    for (let p = 0; p < points; ++p) {
      for (let k = 0; k < 3; ++k) positions[3 * p + k] = read(ix[k], p);
      if (intensity) intensity[p] = read(ii, p);
    }
  } else if (mode === 'ascii') {
    const lines = decoder.decode(bytes.subarray(offset)).split('\n').filter((l) => l.trim());
    if (lines.length < points) throw new PcdError(`the PCD body has ${lines.length} lines, its header says ${points}`);
    for (let p = 0; p < points; ++p) {
      const v = lines[p].trim().split(/\s+/).map(Number);
      for (let k = 0; k < 3; ++k) positions[3 * p + k] = v[ix[k]];
      if (intensity) intensity[p] = v[ii];
    }
  } else {
    throw new PcdError(`DATA ${mode} is not read here`);
  }
  return { points, fields, positions, intensity, header };
}

// LZF (the compression PCL's binary_compressed uses): control bytes below 32 start a run of literals,
// others a back reference of length (ctrl >> 5) + 2 (7: plus the next byte) at a distance from the output.
export function lzfDecompress(input, outLength) {
  const out = new Uint8Array(outLength);
  let ip = 0, op = 0;
  while (ip < input.length) {
    const ctrl = input[ip++];
    if (ctrl < 32) {
      const n = ctrl + 1;
      if (op + n > outLength || ip + n > input.length) throw new PcdError('the compressed PCD body is corrupt (literal run)');
      out.set(input.subarray(ip, ip + n), op);
      ip += n;
      op += n;
    } else {
      let n = ctrl >> 5;
      if (n === 7) n += input[ip++];
      const ref = op - ((ctrl & 0x1f) << 8) - input[ip++] - 1;
      n += 2;
      if (ref < 0 || op + n > outLength || ip > input.length) throw new PcdError('the compressed PCD body is corrupt (reference)');
      for (let i = 0; i < n; ++i) out[op + i] = out[ref + i];
      op += n;
    }
  }
  if (op !== outLength) throw new PcdError(`the compressed PCD body unpacks to ${op} bytes, not ${outLength}`);
  return out;
}
