#!/usr/bin/env node
// Writes a KITTI raw drive folder (velodyne_points, oxts, calib_imu_to_velo.txt; the simulator's output too) as a
// ROS 2 bag with independent writers (npm: @mcap/core, @foxglove/rosmsg2-serialization for CDR, sql.js for
// SQLite), for the reader's tests and benchmarks. The same topics as tools/bags/kitti_to_ros1_bag.py:
//   /velodyne_points  sensor_msgs/msg/PointCloud2   /gps/fix  sensor_msgs/msg/NavSatFix
//   /imu/data         sensor_msgs/msg/Imu           /tf_static tf2_msgs/msg/TFMessage (velodyne -> imu_link)
//
//   node tools/bags/kitti_to_ros2.mjs DRIVE OUT [--format mcap|db3] [--compression none|zstd|lz4]
//        [--no-index] [--frames N] [--fields kitti|velodyne|ouster|hesai|livox] [--chunk-size BYTES]
// OUT ending in .mcap: a bare MCAP file; else a rosbag2 folder (metadata.yaml + OUT_0.mcap or OUT_0.db3).
// --no-index writes MCAP without summary, indexes or statistics (as a reader meets a recording cut short);
// db3 with --compression zstd compresses each message (rosbag2's MESSAGE mode).
// --fields writes the point layout of a LiDAR family, with per-point times spread over a 0.1 s sweep (the
// points themselves are the drive's: these bags test the field conventions, not deskew).
import fs from "node:fs";
import path from "node:path";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import lz4 from "lz4js";
import initSqlJs from "sql.js";

const DEFS = {
  "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec\n",
  "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
  "sensor_msgs/msg/PointField":
    "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n" +
    "string name\nuint32 offset\nuint8 datatype\nuint32 count\n",
  "sensor_msgs/msg/PointCloud2":
    "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\nuint32 point_step\n" +
    "uint32 row_step\nuint8[] data\nbool is_dense\n",
  "sensor_msgs/msg/NavSatStatus": "int8 status\nuint16 service\n",
  "sensor_msgs/msg/NavSatFix":
    "std_msgs/Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n" +
    "float64[9] position_covariance\nuint8 position_covariance_type\n",
  "geometry_msgs/msg/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
  "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
  "sensor_msgs/msg/Imu":
    "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n" +
    "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n" +
    "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
  "geometry_msgs/msg/Transform": "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
  "geometry_msgs/msg/TransformStamped": "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
  "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
};
const DEPS = {
  "sensor_msgs/msg/PointCloud2": ["std_msgs/msg/Header", "builtin_interfaces/msg/Time", "sensor_msgs/msg/PointField"],
  "sensor_msgs/msg/NavSatFix": ["std_msgs/msg/Header", "builtin_interfaces/msg/Time", "sensor_msgs/msg/NavSatStatus"],
  "sensor_msgs/msg/Imu": ["std_msgs/msg/Header", "builtin_interfaces/msg/Time", "geometry_msgs/msg/Quaternion", "geometry_msgs/msg/Vector3"],
  "tf2_msgs/msg/TFMessage": ["geometry_msgs/msg/TransformStamped", "std_msgs/msg/Header", "builtin_interfaces/msg/Time",
                             "geometry_msgs/msg/Transform", "geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion"],
};
// The schema text as rosbag2 records it: the type's definition, then each dependency after a separator.
const schemaText = (type) =>
  [DEFS[type], ...DEPS[type].map((d) => "=".repeat(80) + "\nMSG: " + d.replace("/msg/", "/") + "\n" + DEFS[d])].join("");
const writers = Object.fromEntries(Object.keys(DEPS).map((t) => [t, new MessageWriter(parse(schemaText(t), { ros2: true }))]));

function usage(message) {
  console.error(message + "\nusage: kitti_to_ros2.mjs DRIVE OUT [--format mcap|db3] [--compression none|zstd|lz4] " +
                "[--no-index] [--frames N] [--fields kitti|velodyne|ouster|hesai|livox] [--chunk-size BYTES]");
  process.exit(2);
}

function options(argv) {
  const o = { format: "mcap", compression: "none", index: true, frames: 0, fields: "kitti", chunkSize: 4 << 20, positional: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i], next = () => (i + 1 < argv.length ? argv[++i] : usage(a + " needs a value"));
    if (a === "--format") o.format = next();
    else if (a === "--compression") o.compression = next();
    else if (a === "--no-index") o.index = false;
    else if (a === "--frames") o.frames = Number(next());
    else if (a === "--fields") o.fields = next();
    else if (a === "--chunk-size") o.chunkSize = Number(next());
    else if (a.startsWith("--")) usage("unknown option " + a);
    else o.positional.push(a);
  }
  if (o.positional.length !== 2) usage("DRIVE and OUT needed");
  if (!["mcap", "db3"].includes(o.format)) usage("--format: mcap or db3");
  if (!["none", "zstd", "lz4"].includes(o.compression)) usage("--compression: none, zstd or lz4");
  if (o.format === "db3" && o.compression === "lz4") usage("db3 bags compress with zstd only");
  if (!["kitti", "velodyne", "ouster", "hesai", "livox"].includes(o.fields)) usage("--fields: kitti, velodyne, ouster, hesai or livox");
  return o;
}

function findDrive(root) {
  if (fs.existsSync(path.join(root, "velodyne_points", "data"))) return root;
  for (const e of fs.readdirSync(root, { withFileTypes: true }))
    if (e.isDirectory()) {
      const found = findDrive(path.join(root, e.name));
      if (found) return found;
    }
  return null;
}

// "2011-09-26 13:02:25.964389445" -> {sec, nanosec}, and nanoseconds as a BigInt.
function stampOf(line) {
  const [day, clock] = line.trim().split(" ");
  const [hms, frac = ""] = clock.split(".");
  const sec = Date.UTC(...day.split("-").map((v, k) => Number(v) - (k === 1 ? 1 : 0)), ...hms.split(":").map(Number)) / 1000;
  const nanosec = Number(frac.padEnd(9, "0").slice(0, 9));
  return { sec, nanosec, ns: BigInt(sec) * 1000000000n + BigInt(nanosec) };
}
const readStamps = (file) => fs.readFileSync(file, "utf8").split("\n").filter((l) => l.trim()).map(stampOf);

function quaternionOf(R) {  // row-major 3x3 -> {x, y, z, w}
  const m = [R.slice(0, 3), R.slice(3, 6), R.slice(6, 9)], tr = m[0][0] + m[1][1] + m[2][2];
  if (tr > 0) {
    const s = Math.sqrt(tr + 1) * 2;
    return { x: (m[2][1] - m[1][2]) / s, y: (m[0][2] - m[2][0]) / s, z: (m[1][0] - m[0][1]) / s, w: 0.25 * s };
  }
  const i = [0, 1, 2].reduce((a, k) => (m[k][k] > m[a][a] ? k : a), 0), j = (i + 1) % 3, k = (i + 2) % 3;
  const s = Math.sqrt(1 + m[i][i] - m[j][j] - m[k][k]) * 2, q = [0, 0, 0];
  q[i] = 0.25 * s; q[j] = (m[j][i] + m[i][j]) / s; q[k] = (m[k][i] + m[i][k]) / s;
  return { x: q[0], y: q[1], z: q[2], w: (m[k][j] - m[j][k]) / s };
}

function rpyQuaternion(roll, pitch, yaw) {  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const cr = Math.cos(roll / 2), sr = Math.sin(roll / 2), cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2);
  return { x: sr * cp * cy - cr * sp * sy, y: cr * sp * cy + sr * cp * sy, z: cr * cp * sy - sr * sp * cy, w: cr * cp * cy + sr * sp * sy };
}

function navStatus(posmode) {  // the OXTS position mode as core/io/oxts.cpp reads it
  if ([2, 3, 12, 13, 20, 21].includes(posmode)) return 0;
  if ([4, 7, 8, 14, 18, 22].includes(posmode)) return 1;
  if ([5, 6, 9, 15, 16, 17, 23, 24].includes(posmode)) return 2;
  return -1;
}

// The point layouts of the LiDAR families (sensor_msgs/PointField datatypes: UINT8 2, UINT16 4, UINT32 6,
// FLOAT32 7, FLOAT64 8), each with a writer of one point: (view, offset, x, y, z, intensity, t seconds into the sweep, stamp).
const F = (name, offset, datatype) => ({ name, offset, datatype, count: 1 });
const LAYOUTS = {
  kitti: { step: 16, fields: [F("x", 0, 7), F("y", 4, 7), F("z", 8, 7), F("intensity", 12, 7)], put: () => {} },
  velodyne: {
    step: 22, fields: [F("x", 0, 7), F("y", 4, 7), F("z", 8, 7), F("intensity", 12, 7), F("ring", 16, 4), F("time", 18, 7)],
    put: (v, o, t, ring) => { v.setUint16(o + 16, ring, true); v.setFloat32(o + 18, t, true); },
  },
  ouster: {  // x y z, 4 bytes of padding, intensity, t (ns), reflectivity, ring, ambient, range: Ouster's 48-byte point
    step: 48, fields: [F("x", 0, 7), F("y", 4, 7), F("z", 8, 7), F("intensity", 16, 7), F("t", 20, 6), F("reflectivity", 24, 4),
                       F("ring", 26, 4), F("ambient", 28, 4), F("range", 32, 6)],
    put: (v, o, t, ring) => { v.setUint32(o + 20, Math.round(t * 1e9), true); v.setUint16(o + 26, ring, true); },
    intensityAt: 16,
  },
  hesai: {  // x y z intensity, timestamp float64 absolute, ring
    step: 26, fields: [F("x", 0, 7), F("y", 4, 7), F("z", 8, 7), F("intensity", 12, 7), F("timestamp", 16, 8), F("ring", 24, 4)],
    put: (v, o, t, ring, stamp) => { v.setFloat64(o + 16, stamp + t, true); v.setUint16(o + 24, ring, true); },
  },
  livox: {  // x y z intensity, tag, line, offset_time (ns)
    step: 22, fields: [F("x", 0, 7), F("y", 4, 7), F("z", 8, 7), F("intensity", 12, 7), F("tag", 16, 2), F("line", 17, 2),
                       F("offset_time", 18, 6)],
    put: (v, o, t, ring) => { v.setUint8(o + 17, ring % 6); v.setUint32(o + 18, Math.round(t * 1e9), true); },
  },
};

// A scan's points in a family's layout. The per-point time is the azimuth's share of a 0.1 s sweep.
function cloudData(raw, layout, stampSeconds) {
  const n = Math.floor(raw.length / 16), src = new DataView(raw.buffer, raw.byteOffset, n * 16);
  if (layout === LAYOUTS.kitti) return new Uint8Array(raw.buffer, raw.byteOffset, n * 16);
  const out = new Uint8Array(n * layout.step), v = new DataView(out.buffer);
  for (let i = 0; i < n; ++i) {
    const x = src.getFloat32(16 * i, true), y = src.getFloat32(16 * i + 4, true), z = src.getFloat32(16 * i + 8, true);
    const o = i * layout.step;
    v.setFloat32(o, x, true); v.setFloat32(o + 4, y, true); v.setFloat32(o + 8, z, true);
    v.setFloat32(o + (layout.intensityAt ?? 12), src.getFloat32(16 * i + 12, true), true);
    const t = ((Math.atan2(y, x) + Math.PI) / (2 * Math.PI)) * 0.1;
    const ring = Math.max(0, Math.min(63, Math.round((Math.atan2(z, Math.hypot(x, y)) * 180 / Math.PI + 25) * 64 / 28)));
    layout.put(v, o, t, ring, stampSeconds);
  }
  return out;
}

function* drive(o) {
  const root = findDrive(o.positional[0]);
  if (!root) usage(o.positional[0] + ": no velodyne_points/data below");
  const scanDir = path.join(root, "velodyne_points", "data");
  let scans = fs.readdirSync(scanDir).filter((f) => f.endsWith(".bin")).sort().map((f) => path.join(scanDir, f));
  let stamps = readStamps(path.join(root, "velodyne_points", "timestamps.txt"));
  if (o.frames) { scans = scans.slice(0, o.frames); stamps = stamps.slice(0, o.frames); }
  const header = (st, frame) => ({ stamp: { sec: st.sec, nanosec: st.nanosec }, frame_id: frame });
  const calib = [root, path.dirname(root)].map((d) => path.join(d, "calib_imu_to_velo.txt")).find((f) => fs.existsSync(f));
  if (calib) {
    const vals = {};
    for (const line of fs.readFileSync(calib, "utf8").split("\n")) {
      const [key, rest = ""] = line.split(":");
      if (["R", "T"].includes(key.trim())) vals[key.trim()] = rest.trim().split(/\s+/).map(Number);
    }
    const [x, y, z] = vals.T;
    yield { topic: "/tf_static", type: "tf2_msgs/msg/TFMessage", ns: stamps[0].ns, msg: { transforms: [{
      header: header(stamps[0], "velodyne"), child_frame_id: "imu_link",
      transform: { translation: { x, y, z }, rotation: quaternionOf(vals.R) } }] } };
  }
  const oxtsDir = path.join(root, "oxts", "data");
  if (fs.existsSync(oxtsDir)) {
    let packets = fs.readdirSync(oxtsDir).filter((f) => f.endsWith(".txt")).sort().map((f) => path.join(oxtsDir, f));
    let oxtsStamps = readStamps(path.join(root, "oxts", "timestamps.txt"));
    if (o.frames) { packets = packets.slice(0, o.frames); oxtsStamps = oxtsStamps.slice(0, o.frames); }
    for (let k = 0; k < packets.length && k < oxtsStamps.length; ++k) {
      const v = fs.readFileSync(packets[k], "utf8").trim().split(/\s+/).map(Number), st = oxtsStamps[k];
      const sigma = v[23] > 0 ? v[23] : 10.0, s2 = sigma * sigma;
      yield { topic: "/gps/fix", type: "sensor_msgs/msg/NavSatFix", ns: st.ns, msg: {
        header: header(st, "imu_link"), status: { status: navStatus(v[27]), service: 1 },
        latitude: v[0], longitude: v[1], altitude: v[2], position_covariance: [s2, 0, 0, 0, s2, 0, 0, 0, 4 * s2],
        position_covariance_type: 2 } };
      yield { topic: "/imu/data", type: "sensor_msgs/msg/Imu", ns: st.ns, msg: {
        header: header(st, "imu_link"), orientation: rpyQuaternion(v[3], v[4], v[5]),
        orientation_covariance: [1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 1e-6],
        angular_velocity: { x: v[17], y: v[18], z: v[19] }, angular_velocity_covariance: new Array(9).fill(0),
        linear_acceleration: { x: v[11], y: v[12], z: v[13] }, linear_acceleration_covariance: new Array(9).fill(0) } };
    }
  }
  const layout = LAYOUTS[o.fields];
  for (let k = 0; k < scans.length; ++k) {
    const raw = fs.readFileSync(scans[k]), st = stamps[k], data = cloudData(raw, layout, st.sec + st.nanosec * 1e-9);
    const n = data.length / layout.step;
    yield { topic: "/velodyne_points", type: "sensor_msgs/msg/PointCloud2", ns: st.ns, msg: {
      header: header(st, "velodyne"), height: 1, width: n, fields: layout.fields, is_bigendian: false,
      point_step: layout.step, row_step: layout.step * n, data, is_dense: false } };
  }
}

// A file written in pieces (the MCAP writer's IWritable).
class FileWritable {
  constructor(file) { this.fd = fs.openSync(file, "w"); this.size = 0n; }
  async write(buffer) { fs.writeSync(this.fd, buffer); this.size += BigInt(buffer.byteLength); }
  position() { return this.size; }
  close() { fs.closeSync(this.fd); }
}

async function writeMcap(o, file) {
  await zstd.isLoaded;
  const compressChunk = o.compression === "none" ? undefined
    : o.compression === "zstd" ? (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) })
    : (data) => ({ compression: "lz4", compressedData: lz4.compress(data) });
  const out = new FileWritable(file);
  const writer = new McapWriter({ writable: out, chunkSize: o.chunkSize, compressChunk, useStatistics: o.index,
    useSummaryOffsets: o.index, useChunkIndex: o.index, useMessageIndex: o.index, useAttachmentIndex: o.index,
    useMetadataIndex: o.index, repeatSchemas: o.index, repeatChannels: o.index });
  await writer.start({ profile: "ros2", library: "artslam kitti_to_ros2.mjs (@mcap/core)" });
  const channels = new Map(), counts = new Map();
  let sequence = 0, first = null, last = 0n;
  for (const m of drive(o)) {
    if (!channels.has(m.topic)) {
      const schemaId = await writer.registerSchema({ name: m.type, encoding: "ros2msg", data: new TextEncoder().encode(schemaText(m.type)) });
      channels.set(m.topic, await writer.registerChannel({ schemaId, topic: m.topic, messageEncoding: "cdr", metadata: new Map() }));
    }
    await writer.addMessage({ channelId: channels.get(m.topic), sequence: sequence++, logTime: m.ns, publishTime: m.ns,
                              data: writers[m.type].writeMessage(m.msg) });
    counts.set(m.topic, [m.type, (counts.get(m.topic)?.[1] ?? 0) + 1]);
    if (first === null || m.ns < first) first = m.ns;
    if (m.ns > last) last = m.ns;
  }
  await writer.end();
  out.close();
  return { counts, first: first ?? 0n, last };
}

async function writeDb3(o, file) {
  const SQL = await initSqlJs();
  const db = new SQL.Database();
  // rosbag2's sqlite3 storage (Humble and later): schema, metadata, topics, messages.
  db.run("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);" +
         "INSERT INTO schema VALUES (3, 'humble');" +
         "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);" +
         "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);" +
         "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB NOT NULL);" +
         "CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  await zstd.isLoaded;
  const topics = new Map(), counts = new Map();
  let first = null, last = 0n;
  const insert = db.prepare("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)");
  db.run("BEGIN");
  for (const m of drive(o)) {
    if (!topics.has(m.topic)) {
      db.run("INSERT INTO topics(name, type, serialization_format, offered_qos_profiles) VALUES (?, ?, 'cdr', '')", [m.topic, m.type]);
      topics.set(m.topic, db.exec("SELECT last_insert_rowid()")[0].values[0][0]);
    }
    let data = writers[m.type].writeMessage(m.msg);
    if (o.compression === "zstd") data = zstd.compress(data, 3);
    // sql.js binds numbers as doubles: nanosecond stamps (> 2^53) go in as text the column's affinity makes integers.
    insert.run([topics.get(m.topic), m.ns.toString(), data]);
    counts.set(m.topic, [m.type, (counts.get(m.topic)?.[1] ?? 0) + 1]);
    if (first === null || m.ns < first) first = m.ns;
    if (m.ns > last) last = m.ns;
  }
  db.run("COMMIT");
  insert.free();
  fs.writeFileSync(file, db.export());
  db.close();
  return { counts, first: first ?? 0n, last };
}

function metadataYaml(o, files, { counts, first, last }) {
  const total = [...counts.values()].reduce((a, [, n]) => a + n, 0);
  const lines = ["rosbag2_bagfile_information:", "  version: 5", `  storage_identifier: ${o.format === "db3" ? "sqlite3" : "mcap"}`,
    "  duration:", `    nanoseconds: ${last - first}`, "  starting_time:", `    nanoseconds_since_epoch: ${first}`,
    `  message_count: ${total}`, "  topics_with_message_count:"];
  for (const [topic, [type, n]] of counts)
    lines.push("    - topic_metadata:", `        name: ${topic}`, `        type: ${type}`, "        serialization_format: cdr",
               '        offered_qos_profiles: ""', `      message_count: ${n}`);
  const compressed = o.format === "db3" && o.compression === "zstd";
  lines.push(`  compression_format: "${compressed ? "zstd" : ""}"`, `  compression_mode: "${compressed ? "MESSAGE" : ""}"`,
             "  relative_file_paths:", ...files.map((f) => `    - ${f}`), "  files:");
  for (const f of files)
    lines.push(`    - path: ${f}`, "      starting_time:", `        nanoseconds_since_epoch: ${first}`, "      duration:",
               `        nanoseconds: ${last - first}`, `      message_count: ${total}`);
  return lines.join("\n") + "\n";
}

const o = options(process.argv.slice(2));
const out = o.positional[1];
if (out.endsWith(".mcap")) {
  if (o.format !== "mcap") usage("a .mcap OUT is an MCAP file");
  const r = await writeMcap(o, out);
  console.log(`${out}: ${r.counts.get("/velodyne_points")?.[1] ?? 0} scans`);
} else {
  fs.mkdirSync(out, { recursive: true });
  const name = path.basename(path.resolve(out)) + "_0." + (o.format === "db3" ? "db3" : "mcap");
  const r = o.format === "db3" ? await writeDb3(o, path.join(out, name)) : await writeMcap(o, path.join(out, name));
  fs.writeFileSync(path.join(out, "metadata.yaml"), metadataYaml(o, [name], r));
  console.log(`${out}: ${r.counts.get("/velodyne_points")?.[1] ?? 0} scans (${name})`);
}
