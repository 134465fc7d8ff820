// An independent LAS reader for the tests (loaders.gl's LAS loader, laz-rs variant, which reads LAS 1.4 point
// formats 6-10): prints the file as JSON — the loader's header, every point (float64 positions), intensity and
// classification — and, parsed from the bytes as the LAS 1.4 specification lays them out, the OGC WKT of the
// coordinate system VLR and each point's source id and GPS time (the loader does not return them). Usage: node read_las.mjs FILE.las > out.json
import {load} from '@loaders.gl/core';
import {LAZRsLoader} from '@loaders.gl/las';
import {readFileSync} from 'fs';
import {dirname, join} from 'path';
import {fileURLToPath, pathToFileURL} from 'url';

// Node's fetch reads no file:// URL: the loader's wasm module is given its bytes before the loader asks for it.
const wasmDir = join(dirname(fileURLToPath(import.meta.url)), 'node_modules/@loaders.gl/las/dist/libs/laz-rs-wasm');
const {default: initWasm} = await import(pathToFileURL(join(wasmDir, 'laz_rs_wasm.js')).href);
await initWasm({module_or_path: readFileSync(join(wasmDir, 'laz_rs_wasm_bg.wasm'))});

const raw = readFileSync(process.argv[2]);
const buffer = raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.byteLength);
const data = await load(buffer, LAZRsLoader, {worker: false, las: {fp64: true, skip: 1}});

const view = new DataView(buffer);
const vlrs = [];
let at = view.getUint16(94, true);  // header size
for (let i = 0; i < view.getUint32(100, true); ++i) {
  const user = Buffer.from(buffer, at + 2, 16).toString('latin1').replace(/\0.*$/s, '');
  const record = view.getUint16(at + 18, true), length = view.getUint16(at + 20, true);
  const body = Buffer.from(buffer, at + 54, length).toString('latin1').replace(/\0.*$/s, '');
  vlrs.push({user, record, length, body});
  at += 54 + length;
}
const wkt = vlrs.find((v) => v.user === 'LASF_Projection' && v.record === 2112)?.body ?? null;
// The fields the loader does not return, from the records as format 6 lays them out.
const pointOffset = view.getUint32(96, true), recordLength = view.getUint16(105, true);
const count = Number(view.getBigUint64(247, true));
const source = [], time = [];
for (let i = 0; i < count; ++i) {
  source.push(view.getUint16(pointOffset + recordLength * i + 20, true));
  time.push(view.getFloat64(pointOffset + recordLength * i + 22, true));
}
const header = data.loaderData;
process.stdout.write(JSON.stringify({
  header: {version: header.versionAsString, format: header.pointsFormatId, record_length: header.pointsStructSize,
           count: header.pointsCount, scale: header.scale, offset: header.offset, mins: header.mins, maxs: header.maxs,
           global_encoding: view.getUint16(6, true), vlrs: vlrs.length},
  wkt,
  positions: Array.from(data.attributes.POSITION.value),
  intensity: Array.from(data.attributes.intensity?.value ?? []),
  classification: Array.from(data.attributes.classification?.value ?? []),
  point_source_id: source,
  gps_time: time,
}));
