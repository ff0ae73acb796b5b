#!/usr/bin/env node
// Writes the ROS 2 test recordings of datasets/ros2/ with independent writers: the MCAP
// reference library (@mcap/core), the ROS 2 CDR serializer (@foxglove/rosmsg2-serialization),
// SQLite through sql.js, LZ4 frames through lz4js and zstd through @foxglove/wasm-zstd.
// Run once; the outputs are committed (the tests do not need node):
//   cd tools/ros2_fixtures && npm ci && node make_fixtures.js ../../datasets/ros2 ../../tests/fuzz/corpus
// (the second folder receives small seeds for the mcap and cdr fuzzers).
//
// The recording: a robot walks towards a flight of stairs. Its base frame `base_link` moves in
// the fixed frame `odom` at 0.4 m/s along a heading turning at 0.1 rad/s; a depth camera
// `camera_link`, mounted on the base (the static transform), records the stairs in its own frame
// three times. /tf (50 Hz) and /odom (50 Hz) give the base's pose and velocity.
// walk_truth.json records what was written: the stairs, each cloud's stamp and the base's pose
// and velocity then. walk_cloud0.pcd holds cloud 0's points as the bags hold them.
"use strict";
const fs = require("fs");
const path = require("path");
const { McapWriter, TempBuffer } = require("@mcap/core");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");
const { parse } = require("@foxglove/rosmsg");
const lz4 = require("lz4js");
const zstd = require("@foxglove/wasm-zstd");
const initSqlJs = require("sql.js");

const SEP = "\n================================================================================\n";
const HEADER = "builtin_interfaces/Time stamp\nstring frame_id";
const TIME = "int32 sec\nuint32 nanosec";
const DEFS = {
  "sensor_msgs/msg/PointCloud2": [
    "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n" +
      "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense",
    ["std_msgs/Header", HEADER],
    ["builtin_interfaces/Time", TIME],
    ["sensor_msgs/PointField",
     "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\n" +
       "uint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count"],
  ],
  "tf2_msgs/msg/TFMessage": [
    "geometry_msgs/TransformStamped[] transforms",
    ["geometry_msgs/TransformStamped",
     "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform"],
    ["std_msgs/Header", HEADER],
    ["builtin_interfaces/Time", TIME],
    ["geometry_msgs/Transform", "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation"],
    ["geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z"],
    ["geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1"],
  ],
  "nav_msgs/msg/Odometry": [
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n" +
      "geometry_msgs/TwistWithCovariance twist",
    ["std_msgs/Header", HEADER],
    ["builtin_interfaces/Time", TIME],
    ["geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose pose\nfloat64[36] covariance"],
    ["geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation"],
    ["geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z"],
    ["geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1"],
    ["geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist twist\nfloat64[36] covariance"],
    ["geometry_msgs/Twist", "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular"],
    ["geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z"],
  ],
};
/// The ros2msg schema text: the message, then each dependency after a separator line.
function schemaText(type) {
  const [main, ...deps] = DEFS[type];
  return main + deps.map(([name, text]) => SEP + "MSG: " + name + "\n" + text).join("") + "\n";
}
const writers = {};
for (const type of Object.keys(DEFS))
  writers[type] = new MessageWriter(parse(schemaText(type), { ros2: true }));
const cdr = (type, msg) => writers[type].writeMessage(msg);

// ---- The scene and the walk ----
const STAIRS = { x0: 1.6, rise: 0.15, run: 0.3, steps: 4 };  // in odom; the ground is z = 0
function height(x) {
  const k = Math.floor((x - STAIRS.x0) / STAIRS.run) + 1;
  return Math.max(0, Math.min(STAIRS.steps, k)) * STAIRS.rise;
}
const T0 = 1700000000;  // stamps: seconds since the epoch at the walk's start
const SPEED = 0.4, TURN = 0.1, BASE_Z = 0.45;
function basePose(t) {  // position and yaw of base_link in odom at t (s since T0)
  const yaw = 0.05 + TURN * t;
  // x(t) = x0 + integral of v cos(yaw): closed form.
  const x = 0.1 + (SPEED / TURN) * (Math.sin(yaw) - Math.sin(0.05));
  const y = -0.05 - (SPEED / TURN) * (Math.cos(yaw) - Math.cos(0.05));
  return { p: [x, y, BASE_Z], yaw, v: [SPEED * Math.cos(yaw), SPEED * Math.sin(yaw), 0] };
}
// camera_link in base_link: 0.25 m ahead, 0.3 m up, pitched 0.5 rad down (about +y).
const CAM = { p: [0.25, 0.0, 0.3], pitch: 0.5 };
const quatYaw = (yaw) => ({ x: 0, y: 0, z: Math.sin(yaw / 2), w: Math.cos(yaw / 2) });
const quatPitch = (a) => ({ x: 0, y: Math.sin(a / 2), z: 0, w: Math.cos(a / 2) });
const CLOUD_TIMES = [0.2, 0.7, 1.2];

/// Points of the stairs (and their risers) on a 2 cm grid, in odom.
function scenePoints() {
  const pts = [];
  for (let i = 0; i <= 130; ++i)
    for (let j = 0; j <= 40; ++j) {
      const x = 0.5 + 0.02 * i + 0.004, y = -0.4 + 0.02 * j;
      pts.push([x, y, height(x)]);
    }
  for (let k = 1; k <= STAIRS.steps; ++k) {  // the risers' faces
    const x = STAIRS.x0 + (k - 1) * STAIRS.run;
    for (let z = (k - 1) * STAIRS.rise + 0.01; z < k * STAIRS.rise - 0.005; z += 0.02)
      for (let j = 0; j <= 40; ++j) pts.push([x, -0.4 + 0.02 * j, z]);
  }
  return pts;
}
/// odom -> camera_link at t: p_odom = R_b (R_c p + c) + b.
function toCamera(t, q) {
  const b = basePose(t);
  const dx = q[0] - b.p[0], dy = q[1] - b.p[1], dz = q[2] - b.p[2];
  const cy = Math.cos(b.yaw), sy = Math.sin(b.yaw);
  const xb = cy * dx + sy * dy - CAM.p[0], yb = -sy * dx + cy * dy - CAM.p[1], zb = dz - CAM.p[2];
  const cp = Math.cos(CAM.pitch), sp = Math.sin(CAM.pitch);  // R_c = rotation about y by pitch
  return [cp * xb - sp * zb, yb, sp * xb + cp * zb];
}
const stamp = (t) => {
  const ns = BigInt(T0) * 1000000000n + BigInt(Math.round(t * 1e9));
  return { ns, time: { sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) } };
};

function cloudMessage(t, index, limit = Infinity) {
  const pts = scenePoints().slice(0, limit).map((q) => toCamera(t, q));
  const step = 16;
  const data = new Uint8Array(pts.length * step);
  const view = new DataView(data.buffer);
  pts.forEach((p, i) => {
    view.setFloat32(i * step, p[0], true);
    view.setFloat32(i * step + 4, p[1], true);
    view.setFloat32(i * step + 8, p[2], true);
    view.setFloat32(i * step + 12, index + 1, true);  // intensity: the cloud's number
  });
  const field = (name, offset) => ({ name, offset, datatype: 7, count: 1 });
  return {
    header: { stamp: stamp(t).time, frame_id: "camera_link" },
    height: 1, width: pts.length,
    fields: [field("x", 0), field("y", 4), field("z", 8), field("intensity", 12)],
    is_bigendian: false, point_step: step, row_step: step * pts.length, data, is_dense: true,
  };
}
function tfMessage(t) {
  const b = basePose(t);
  return { transforms: [{
    header: { stamp: stamp(t).time, frame_id: "odom" }, child_frame_id: "base_link",
    transform: { translation: { x: b.p[0], y: b.p[1], z: b.p[2] }, rotation: quatYaw(b.yaw) },
  }] };
}
function tfStatic() {
  return { transforms: [{
    header: { stamp: stamp(0).time, frame_id: "base_link" }, child_frame_id: "camera_link",
    transform: { translation: { x: CAM.p[0], y: CAM.p[1], z: CAM.p[2] }, rotation: quatPitch(CAM.pitch) },
  }] };
}
function odomMessage(t) {
  const b = basePose(t);
  const cov = new Array(36).fill(0);
  // The twist in the child frame (base_link): the forward speed, the turn rate.
  return {
    header: { stamp: stamp(t).time, frame_id: "odom" }, child_frame_id: "base_link",
    pose: { pose: { position: { x: b.p[0], y: b.p[1], z: b.p[2] }, orientation: quatYaw(b.yaw) }, covariance: cov },
    twist: { twist: { linear: { x: SPEED, y: 0, z: 0 }, angular: { x: 0, y: 0, z: TURN } }, covariance: cov },
  };
}

/// Every message of the recording in log-time order: {topic, type, log_ns, data}.
function recording() {
  const out = [];
  const add = (topic, type, t, msg, latency = 0.001) =>
    out.push({ topic, type, log_ns: stamp(t + latency).ns, data: cdr(type, msg) });
  add("/tf_static", "tf2_msgs/msg/TFMessage", 0, tfStatic(), 0);
  for (let k = 0; k <= 70; ++k) {
    const t = 0.02 * k;
    add("/tf", "tf2_msgs/msg/TFMessage", t, tfMessage(t));
    add("/odom", "nav_msgs/msg/Odometry", t, odomMessage(t), 0.002);
  }
  CLOUD_TIMES.forEach((t, i) => add("/camera/points", "sensor_msgs/msg/PointCloud2", t, cloudMessage(t, i), 0.03));
  out.sort((a, b) => (a.log_ns < b.log_ns ? -1 : a.log_ns > b.log_ns ? 1 : 0));
  return out;
}

async function writeMcap(file, msgs, options) {
  const buf = new TempBuffer();
  const w = new McapWriter({ writable: buf, ...options });
  await w.start({ profile: "ros2", library: "footholds fixtures (@mcap/core)" });
  const channels = {};
  for (const m of msgs) {
    if (channels[m.topic] !== undefined) continue;
    const schemaId = await w.registerSchema({
      name: m.type, encoding: "ros2msg", data: new TextEncoder().encode(schemaText(m.type)) });
    channels[m.topic] = await w.registerChannel({
      topic: m.topic, schemaId, messageEncoding: "cdr", metadata: new Map() });
  }
  let seq = 0;
  for (const m of msgs)
    await w.addMessage({ channelId: channels[m.topic], sequence: seq++, logTime: m.log_ns,
                         publishTime: m.log_ns, data: m.data });
  await w.end();
  fs.writeFileSync(file, buf.get());
}

function metadataYaml(dir, storage, files, msgs) {
  const topics = [...new Map(msgs.map((m) => [m.topic, m.type])).entries()];
  const first = msgs[0].log_ns, last = msgs[msgs.length - 1].log_ns;
  const lines = [
    "rosbag2_bagfile_information:", "  version: 5", `  storage_identifier: ${storage}`,
    "  duration:", `    nanoseconds: ${last - first}`, "  starting_time:",
    `    nanoseconds_since_epoch: ${first}`, `  message_count: ${msgs.length}`,
    "  topics_with_message_count:",
  ];
  for (const [name, type] of topics) {
    lines.push("    - topic_metadata:", `        name: ${name}`, `        type: ${type}`,
               "        serialization_format: cdr", '        offered_qos_profiles: ""',
               `      message_count: ${msgs.filter((m) => m.topic === name).length}`);
  }
  lines.push("  compression_format: \"\"", "  compression_mode: \"\"", "  relative_file_paths:");
  for (const f of files) lines.push(`    - ${f}`);
  lines.push("  files:");
  for (const f of files)
    lines.push(`    - path: ${f}`, "      starting_time:", `        nanoseconds_since_epoch: ${first}`,
               "      duration:", `        nanoseconds: ${last - first}`, `      message_count: ${msgs.length}`);
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, "metadata.yaml"), lines.join("\n") + "\n");
}

async function writeDb3(file, msgs) {
  const SQL = await initSqlJs();
  const db = new SQL.Database();
  db.run("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);");
  db.run("INSERT INTO schema VALUES (3, 'humble');");
  db.run("CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL," +
         "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);");
  db.run("CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL," +
         "timestamp INTEGER NOT NULL, data BLOB NOT NULL);");
  db.run("CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  const ids = {};
  for (const m of msgs) {
    if (ids[m.topic] !== undefined) continue;
    ids[m.topic] = Object.keys(ids).length + 1;
    db.run("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", [ids[m.topic], m.topic, m.type]);
  }
  // sql.js binds numbers as doubles: the nanosecond stamps (2^60) go in as text, cast back.
  const ins = db.prepare("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, CAST(? AS INTEGER), ?)");
  for (const m of msgs) ins.run([ids[m.topic], m.log_ns.toString(), m.data]);
  ins.free();
  fs.writeFileSync(file, Buffer.from(db.export()));
  db.close();
}

function writePcd(file, msg) {
  const n = msg.width;
  const header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n" +
    "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n" + `WIDTH ${n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n` +
    `POINTS ${n}\nDATA binary\n`;
  fs.writeFileSync(file, Buffer.concat([Buffer.from(header, "ascii"), Buffer.from(msg.data)]));
}

async function main() {
  const out = process.argv[2];
  if (!out) throw new Error("usage: node make_fixtures.js OUT_DIR");
  await zstd.isLoaded;
  fs.mkdirSync(out, { recursive: true });
  const msgs = recording();
  const chunked = { useChunks: true, chunkSize: 64 * 1024 };
  await writeMcap(path.join(out, "walk_zstd.mcap"), msgs, { ...chunked,
    compressChunk: (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) }) });
  await writeMcap(path.join(out, "walk_lz4.mcap"), msgs, { ...chunked,
    compressChunk: (d) => ({ compression: "lz4", compressedData: Uint8Array.from(lz4.compress(d)) }) });
  await writeMcap(path.join(out, "walk_uncompressed.mcap"), msgs, { ...chunked,
    compressChunk: (d) => ({ compression: "", compressedData: d }) });
  // A rosbag2 folder in the MCAP storage, its file unchunked (messages in the data section).
  metadataYaml(path.join(out, "walk_mcap_folder"), "mcap", ["walk_mcap_folder_0.mcap"], msgs);
  await writeMcap(path.join(out, "walk_mcap_folder", "walk_mcap_folder_0.mcap"), msgs,
                  { useChunks: false });
  metadataYaml(path.join(out, "walk_db3"), "sqlite3", ["walk_db3_0.db3"], msgs);
  await writeDb3(path.join(out, "walk_db3", "walk_db3_0.db3"), msgs);
  writePcd(path.join(out, "walk_cloud0.pcd"), cloudMessage(CLOUD_TIMES[0], 0));
  const truth = {
    note: "written by tools/ros2_fixtures/make_fixtures.js: the truth of the walk recordings",
    fixed_frame: "odom", base_frame: "base_link", sensor_frame: "camera_link",
    cloud_topic: "/camera/points", tf_topic: "/tf", odom_topic: "/odom",
    stairs: { ...STAIRS, ground_z: 0, y_min: -0.4, y_max: 0.4 },
    camera_in_base: { translation: CAM.p, pitch: CAM.pitch },
    clouds: CLOUD_TIMES.map((t, i) => {
      const b = basePose(t);
      const s = stamp(t);
      return { index: i, stamp: Number(s.ns) / 1e9, log_time_since_start:
                 Number(s.ns + 30000000n - msgs[0].log_ns) / 1e9,
               base_position: b.p, base_yaw: b.yaw, base_velocity: b.v, yaw_rate: TURN };
    }),
  };
  fs.writeFileSync(path.join(out, "walk_truth.json"), JSON.stringify(truth, null, 2) + "\n");
  const seeds = process.argv[3];
  if (seeds) {  // small recordings and messages for the fuzzers
    const tiny = [
      { topic: "/tf", type: "tf2_msgs/msg/TFMessage", log_ns: 1000n, data: cdr("tf2_msgs/msg/TFMessage", tfMessage(0)) },
      { topic: "/odom", type: "nav_msgs/msg/Odometry", log_ns: 2000n, data: cdr("nav_msgs/msg/Odometry", odomMessage(0)) },
      { topic: "/points", type: "sensor_msgs/msg/PointCloud2", log_ns: 3000n,
        data: cdr("sensor_msgs/msg/PointCloud2", cloudMessage(0, 0, 3)) },
    ];
    const m = path.join(seeds, "mcap"), c = path.join(seeds, "cdr");
    fs.mkdirSync(m, { recursive: true });
    fs.mkdirSync(c, { recursive: true });
    await writeMcap(path.join(m, "tiny_zstd.mcap"), tiny, { useChunks: true,
      compressChunk: (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) }) });
    await writeMcap(path.join(m, "tiny_lz4.mcap"), tiny, { useChunks: true,
      compressChunk: (d) => ({ compression: "lz4", compressedData: Uint8Array.from(lz4.compress(d)) }) });
    await writeMcap(path.join(m, "tiny_unchunked.mcap"), tiny, { useChunks: false });
    // The cdr harness reads its first byte as the message type: 0 cloud, 1 TF, 2 odometry.
    const withType = (k, d) => Buffer.concat([Buffer.from([k]), Buffer.from(d)]);
    fs.writeFileSync(path.join(c, "cloud"), withType(0, tiny[2].data));
    fs.writeFileSync(path.join(c, "tf"), withType(1, tiny[0].data));
    fs.writeFileSync(path.join(c, "odom"), withType(2, tiny[1].data));
  }
  console.log(`wrote ${msgs.length} messages per recording to ${out}`);
}
main().catch((e) => { console.error(e); process.exit(1); });
