#!/usr/bin/env node
// Reads an MCAP file written by `footholds ... --mcap` back with implementations independent
// of footholds (the MCAP reference reader @mcap/core, the ROS 2 CDR decoder
// @foxglove/rosmsg2-serialization, the definitions parser @foxglove/rosmsg and the standard ROS
// 2 Humble definitions of @foxglove/rosmsg-msgs-common, all pinned in package-lock.json) and
// checks it against the run's own outputs:
//   node check_mcap.js FILE.mcap [--run DIR] [--atlas DIR] [--recording REC --topic T]
//                                [--grid-formula W,H] [--frame F]
// --run DIR: a run's folder (footholds.json) or a recording's (msg-NNNN/footholds.json);
// --atlas DIR: an atlas's folder (atlas.json, raster.json, raster_*.png);
// --recording REC --topic T: the input recording (an MCAP): the output's stamps must be its
//   clouds' header stamps, exactly;
// --grid-formula W,H: the file holds one GridMap of W x H cells written by the test program
//   mcap_grid_fixture, whose raster cell (col, row) of layer L holds 1000 L + 100 row + col.
// Exit 0 when every check passes; each failure is printed, exit 1.
"use strict";
const fs = require("fs");
const path = require("path");
const zlib = require("zlib");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const { parse } = require("@foxglove/rosmsg");
const { ros2humble } = require("@foxglove/rosmsg-msgs-common");
const { crc32 } = require("@foxglove/crc");
const zstd = require("@foxglove/wasm-zstd");

const args = process.argv.slice(2);
const file = args[0];
const opt = {};
for (let i = 1; i < args.length; i += 2) opt[args[i].replace(/^--/, "")] = args[i + 1];

let failures = 0;
function check(ok, what) {
  if (!ok) {
    failures++;
    if (failures <= 40) console.error("FAIL: " + what);
  }
}
const near = (a, b, tol) => Math.abs(a - b) <= tol;

// ---- The standard definitions of the types no msgs-common package holds: grid_map_msgs'
// ROS 2 messages (grid_map's grid_map_msgs/msg/GridMap.msg and GridMapInfo.msg).
const GRID_MAP = {
  "grid_map_msgs/GridMap": [
    ["std_msgs/Header", "header", false], ["grid_map_msgs/GridMapInfo", "info", false],
    ["string", "layers", true], ["string", "basic_layers", true],
    ["std_msgs/Float32MultiArray", "data", true], ["uint16", "outer_start_index", false],
    ["uint16", "inner_start_index", false]],
  "grid_map_msgs/GridMapInfo": [
    ["float64", "resolution", false], ["float64", "length_x", false],
    ["float64", "length_y", false], ["geometry_msgs/Pose", "pose", false]],
};

function fieldKey(f) {
  return JSON.stringify([f.type, f.name, !!f.isArray, f.arrayLength ?? null, !!f.isConstant,
    f.isConstant ? f.value : null, f.defaultValue ?? null, f.upperBound ?? null,
    f.arrayUpperBound ?? null]);
}

/// The schema's definitions equal the standard ones, type by type.
function checkSchema(schema) {
  check(schema.encoding === "ros2msg", `schema ${schema.name}: encoding ${schema.encoding}`);
  const text = new TextDecoder().decode(schema.data);
  const defs = parse(text, { ros2: true });
  const top = schema.name.replace("/msg/", "/");
  const seen = new Set();
  defs.forEach((d, i) => {
    const name = i === 0 ? top : d.name;
    seen.add(name);
    let want;
    if (GRID_MAP[name]) {
      want = GRID_MAP[name].map(([type, n, isArray]) => ({ type, name: n, isArray,
        isComplex: !/^(string|uint16|float64)$/.test(type) }));
    } else if (ros2humble[name]) {
      want = ros2humble[name].definitions;
    } else {
      check(false, `schema ${schema.name}: type ${name} is no standard ROS 2 Humble type`);
      return;
    }
    const got = d.definitions.map(fieldKey), exp = want.map(fieldKey);
    check(JSON.stringify(got) === JSON.stringify(exp),
      `schema ${schema.name}: ${name} differs from the standard definition:\n  got  ${got.join("\n       ")}\n  want ${exp.join("\n       ")}`);
  });
  return defs;
}

// ---- PNG (16-bit grey, the atlas's raster layers), decoded here with node's zlib.
function readGray16(file) {
  const b = fs.readFileSync(file);
  let pos = 8, w = 0, h = 0;
  const idat = [];
  while (pos < b.length) {
    const len = b.readUInt32BE(pos), type = b.toString("latin1", pos + 4, pos + 8);
    const data = b.subarray(pos + 8, pos + 8 + len);
    if (type === "IHDR") {
      w = data.readUInt32BE(0); h = data.readUInt32BE(4);
      if (data[8] !== 16 || data[9] !== 0 || data[12] !== 0) throw new Error(file + ": not 16-bit grey");
    } else if (type === "IDAT") idat.push(data);
    pos += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = 2 * w, bpp = 2;
  const out = new Uint16Array(w * h);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < h; y++) {
    const f = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? line[x - bpp] : 0, up = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      let p = 0;
      if (f === 1) p = a; else if (f === 2) p = up; else if (f === 3) p = (a + up) >> 1;
      else if (f === 4) {
        const q = a + up - c, pa = Math.abs(q - a), pb = Math.abs(q - up), pc = Math.abs(q - c);
        p = pa <= pb && pa <= pc ? a : pb <= pc ? up : c;
      }
      line[x] = (line[x] + p) & 0xff;
    }
    for (let x = 0; x < w; x++) out[y * w + x] = line.readUInt16BE(2 * x);
    prev = line;
  }
  return { w, h, data: out };
}

// ---- Reading the file.
async function readAll(bytes) {
  await zstd.isLoaded;
  const decompressHandlers = { zstd: (buf, size) => zstd.decompress(buf, Number(size)) };
  // 1. A stream read of every record, CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  stream.append(bytes);
  const records = [];
  for (let r; (r = stream.nextRecord()); ) records.push(r);
  check(stream.done(), "the stream reader did not reach the end of the file");
  // 2. An indexed read through the summary: statistics, chunk indexes, message indexes.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const viaIndex = [];
  for await (const m of indexed.readMessages()) viaIndex.push(m);
  return { records, indexed, viaIndex };
}

function toWorld(plane, s, z) {
  return [plane.com[0] + s * plane.direction[0], plane.com[1] + s * plane.direction[1], z];
}

function samePoints(got, want, what) {
  check(got.length === want.length, `${what}: ${got.length} points, expected ${want.length}`);
  for (let i = 0; i < Math.min(got.length, want.length); i++) {
    const g = got[i], w = want[i];
    check(near(g.x, w[0], 1e-6) && near(g.y, w[1], 1e-6) && near(g.z, w[2], 1e-6),
      `${what}: point ${i} is (${g.x}, ${g.y}, ${g.z}), expected (${w.join(", ")})`);
  }
}

async function main() {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const { records, indexed, viaIndex } = await readAll(bytes);

  const header = records.find((r) => r.type === "Header");
  check(header && header.profile === "ros2", `profile ${header && header.profile}, expected ros2`);
  // The data section's CRC: every byte before the data end record.
  let dataEndAt = -1;
  for (let pos = 8; pos < bytes.length; ) {
    const op = bytes[pos];
    const len = Number(new DataView(bytes.buffer, bytes.byteOffset + pos + 1, 8).getBigUint64(0, true));
    if (op === 0x0f) { dataEndAt = pos; break; }
    pos += 9 + len;
  }
  const dataEnd = records.find((r) => r.type === "DataEnd");
  check(dataEndAt > 0 && dataEnd && dataEnd.dataSectionCrc === crc32(bytes.subarray(0, dataEndAt)),
    "the data section's CRC");
  check(records.some((r) => r.type === "Chunk"), "the messages are in chunks");

  // Schemas: the standard definitions; channels: cdr.
  const readers = new Map();
  for (const [id, s] of indexed.schemasById) readers.set(id, new MessageReader(checkSchema(s)));
  const topics = new Map();
  for (const [id, c] of indexed.channelsById) {
    check(c.messageEncoding === "cdr", `channel ${c.topic}: encoding ${c.messageEncoding}`);
    topics.set(id, { topic: c.topic, schema: indexed.schemasById.get(c.schemaId).name, reader: readers.get(c.schemaId) });
  }

  // The stream's messages and the indexed read's agree; the statistics count them.
  const streamed = records.filter((r) => r.type === "Message");
  check(streamed.length === viaIndex.length,
    `${streamed.length} messages in the data, ${viaIndex.length} through the indexes`);
  const key = (m) => `${m.channelId}/${m.logTime}/${m.sequence}/${Buffer.from(m.data).toString("base64")}`;
  const a = streamed.map(key).sort(), b = viaIndex.map(key).sort();
  check(JSON.stringify(a) === JSON.stringify(b), "the indexed read's messages differ from the data's");
  const st = indexed.statistics;
  check(st && Number(st.messageCount) === streamed.length, "statistics.message_count");
  check(st && st.channelCount === indexed.channelsById.size && st.schemaCount === indexed.schemasById.size,
    "statistics: channel and schema counts");
  check(st && Number(st.chunkCount) === indexed.chunkIndexes.length, "statistics.chunk_count");
  for (const [ch, n] of st.channelMessageCounts)
    check(Number(n) === streamed.filter((m) => m.channelId === ch).length, `statistics: channel ${ch}'s count`);
  const times = streamed.map((m) => m.logTime);
  const min = times.reduce((x, y) => (y < x ? y : x), times[0]), max = times.reduce((x, y) => (y > x ? y : x), times[0]);
  check(st.messageStartTime === min && st.messageEndTime === max, "statistics: start and end times");
  for (const ci of indexed.chunkIndexes) {
    const inChunk = viaIndex.filter((m) => m.logTime >= ci.messageStartTime && m.logTime <= ci.messageEndTime);
    check(inChunk.length > 0, "a chunk index over no message");
  }

  // Every message decodes; its header stamp is its log time.
  const decoded = [];
  for (const m of streamed) {
    const t = topics.get(m.channelId);
    let msg;
    try { msg = t.reader.readMessage(m.data); } catch (e) { check(false, `${t.topic}: does not decode: ${e}`); continue; }
    decoded.push({ topic: t.topic, schema: t.schema, logTime: m.logTime, msg });
    const stamps = t.topic === "/footholds/markers" ? msg.markers.map((k) => k.header.stamp)
      : t.topic === "/tf_static" ? msg.transforms.map((k) => k.header.stamp) : [msg.header.stamp];
    for (const s of stamps)
      check(BigInt(s.sec) * 1000000000n + BigInt(s.nanosec) === m.logTime, `${t.topic}: a header stamp is not the log time`);
    if (opt.frame && t.topic !== "/tf_static") {
      const frames = t.topic === "/footholds/markers" ? msg.markers.map((k) => k.header.frame_id) : [msg.header.frame_id];
      for (const f of frames) check(f === opt.frame, `${t.topic}: frame ${f}, expected ${opt.frame}`);
    }
  }
  const expectTypes = { "/footholds/markers": "visualization_msgs/msg/MarkerArray",
    "/footholds/points": "sensor_msgs/msg/PointCloud2", "/footholds/map": "grid_map_msgs/msg/GridMap",
    "/tf_static": "tf2_msgs/msg/TFMessage" };
  for (const d of decoded) check(expectTypes[d.topic] === d.schema, `topic ${d.topic} of type ${d.schema}`);
  const byTopic = (topic) => decoded.filter((d) => d.topic === topic);

  // The input recording's clouds: their header stamps, exactly.
  if (opt.recording) {
    const rec = new Uint8Array(fs.readFileSync(opt.recording));
    const r = await readAll(rec);
    const want = [];
    for (const m of r.viaIndex) {
      const c = r.indexed.channelsById.get(m.channelId);
      if (c.topic !== opt.topic) continue;
      const reader = new MessageReader(parse(new TextDecoder().decode(r.indexed.schemasById.get(c.schemaId).data), { ros2: true }));
      const s = reader.readMessage(m.data).header.stamp;
      want.push(BigInt(s.sec) * 1000000000n + BigInt(s.nanosec));
    }
    const got = byTopic("/footholds/markers").map((d) => d.logTime);
    check(JSON.stringify(got.map(String)) === JSON.stringify(want.map(String)),
      `the markers' stamps ${got} are not the recording's ${want}`);
  }

  // A run's (or a recording's runs') footholds, terrain, CoM and points.
  if (opt.run) {
    const dirs = fs.existsSync(path.join(opt.run, "footholds.json")) ? [opt.run]
      : fs.readdirSync(opt.run).filter((n) => /^msg-\d+$/.test(n)).sort().map((n) => path.join(opt.run, n));
    const markers = byTopic("/footholds/markers"), points = byTopic("/footholds/points");
    check(markers.length === dirs.length, `${markers.length} marker arrays for ${dirs.length} runs`);
    dirs.forEach((dir, k) => {
      const map = JSON.parse(fs.readFileSync(path.join(dir, "footholds.json"), "utf8"));
      const m = markers[k] && markers[k].msg.markers;
      if (!m) return;
      if (map.input.bag && map.input.bag.stamp !== undefined)
        check(near(Number(markers[k].logTime) / 1e9, map.input.bag.stamp, 1e-6), `${dir}: stamp`);
      const ns = (n) => m.filter((x) => x.ns === n && x.action === 0);
      const cands = map.capture.candidates;
      samePoints(ns("feasible")[0].points, cands.filter((c) => c.feasible).map((c) => c.world), `${dir}: feasible footholds`);
      samePoints(ns("infeasible")[0].points, cands.filter((c) => !c.feasible).map((c) => c.world), `${dir}: infeasible capture points`);
      check(ns("feasible")[0].type === 7 && ns("feasible")[0].color.r > 0.5 && ns("infeasible")[0].color.b > 0.5,
        `${dir}: feasible red, infeasible blue sphere lists`);
      const lines = ns("terrain");
      check(lines.length === map.terrain.length, `${dir}: ${lines.length} terrain lines, ${map.terrain.length} polylines`);
      lines.forEach((l, i) => samePoints(l.points, (map.terrain[i] || []).map(([s, z]) => toWorld(map.push_plane, s, z)), `${dir}: terrain ${i}`));
      const com = ns("com")[0];
      check(com && com.type === 0 && near(com.points[0].x, map.push_plane.com[0], 1e-9) &&
        near(com.points[0].z, map.push_plane.com[2], 1e-9), `${dir}: the CoM arrow`);
      const sp = map.capture.straight_path;
      if (sp && sp.x !== undefined) {
        const w = toWorld(map.push_plane, sp.x, sp.z), p = ns("straight_path_capture_point")[0];
        check(p && near(p.pose.position.x, w[0], 1e-6) && near(p.pose.position.z, w[2], 1e-6), `${dir}: the straight-path capture point`);
      }
      if (map.capture.chosen !== undefined && map.capture.chosen !== null) {
        const c = cands[map.capture.chosen.index ?? map.capture.chosen];
        const p = ns("chosen_step").find((x) => x.type === 2);
        if (c) check(p && near(p.pose.position.x, c.world[0], 1e-6) && near(p.pose.position.z, c.world[2], 1e-6), `${dir}: the chosen step`);
      }
      const pc = points[k] && points[k].msg;
      check(pc && pc.width === map.input.points_used && pc.point_step === 12 &&
        pc.fields.map((f) => f.name).join() === "x,y,z" && pc.data.length === 12 * pc.width,
        `${dir}: the points message holds the ${map.input.points_used} points used`);
    });
  }

  // --tf-child C: /tf_static ties the world to the cloud's frame C by the frame option's
  // transform (footholds.json input.frame: world = R p + t).
  if (opt["tf-child"]) {
    const tf = byTopic("/tf_static");
    check(tf.length === 1, `${tf.length} /tf_static messages, expected 1`);
    const map = JSON.parse(fs.readFileSync(path.join(opt.run, "footholds.json"), "utf8"));
    const t = tf[0] && tf[0].msg.transforms[0];
    if (t) {
      check(t.header.frame_id === "world" && t.child_frame_id === opt["tf-child"], `/tf_static: ${t.header.frame_id} -> ${t.child_frame_id}`);
      const { x, y, z, w } = t.transform.rotation;
      const R = [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)];
      R.forEach((v, k) => check(near(v, map.input.frame.rotation[k], 1e-9), `/tf_static: rotation ${k}: ${v} vs ${map.input.frame.rotation[k]}`));
      const tr = t.transform.translation;
      [tr.x, tr.y, tr.z].forEach((v, k) => check(near(v, map.input.frame.translation[k], 1e-12), `/tf_static: translation ${k}`));
    }
  }

  // An atlas: every push's footholds; the raster layers as a grid_map, cell by cell.
  if (opt.atlas) {
    const atlas = JSON.parse(fs.readFileSync(path.join(opt.atlas, "atlas.json"), "utf8"));
    const m = byTopic("/footholds/markers")[0].msg.markers;
    const red = m.filter((x) => x.ns === "feasible"), blue = m.filter((x) => x.ns === "infeasible");
    check(red.length === atlas.pushes.length && blue.length === atlas.pushes.length, "one marker per push and kind");
    atlas.pushes.forEach((p, k) => {
      samePoints(red[k].points, p.candidates.filter((c) => c.feasible).map((c) => c.world), `push ${k}: feasible`);
      samePoints(blue[k].points, p.candidates.filter((c) => !c.feasible).map((c) => c.world), `push ${k}: infeasible`);
    });
    const raster = JSON.parse(fs.readFileSync(path.join(opt.atlas, "raster.json"), "utf8"));
    const g = byTopic("/footholds/map")[0].msg;
    const names = ["min_speed", "max_speed", "directions", "elevation"].concat(raster.layers.steps ? ["steps"] : []);
    check(g.layers.join() === names.join(), `layers ${g.layers}, expected ${names}`);
    const W = raster.width, H = raster.height, res = raster.resolution;
    check(near(g.info.resolution, res, 1e-12) && near(g.info.length_x, W * res, 1e-9) && near(g.info.length_y, H * res, 1e-9), "the grid's size");
    check(near(g.info.pose.position.x, raster.origin[0] + W * res / 2, 1e-9) && near(g.info.pose.position.y, raster.origin[1] + H * res / 2, 1e-9), "the grid's centre");
    g.layers.forEach((name, L) => {
      const layer = raster.layers[name], png = readGray16(path.join(opt.atlas, layer.file));
      const d = g.data[L];
      check(d.layout.dim[0].label === "column_index" && d.layout.dim[0].size === H && d.layout.dim[1].label === "row_index" && d.layout.dim[1].size === W,
        `${name}: the layout`);
      let bad = 0;
      for (let j = 0; j < H; j++) for (let i = 0; i < W; i++) {
        // grid_map (i, j): i from the +x edge, j from the +y edge -> raster (col, row) =
        // (W - 1 - i, H - 1 - j); the PNG's row 0 is the highest y: image row = j, column = col.
        const v = d.data[j * W + i], px = png.data[j * W + (W - 1 - i)];
        const want = px === 0 ? NaN : layer.offset + layer.scale * px;
        const ok = Number.isNaN(want) ? Number.isNaN(v) : near(v, want, layer.scale / 2 + 1e-6);
        if (!ok && bad++ < 3) check(false, `${name} (${i}, ${j}): ${v}, the PNG says ${want}`);
      }
      check(bad === 0, `${name}: ${bad} cells differ from the PNG`);
    });
  }

  // The test program's non-square grid: layer L's raster cell (col, row) = 1000 L + 100 row + col.
  if (opt["grid-formula"]) {
    const [W, H] = opt["grid-formula"].split(",").map(Number);
    const g = byTopic("/footholds/map")[0].msg;
    check(g.info.length_x / g.info.resolution > W - 0.5 && g.info.length_x / g.info.resolution < W + 0.5 &&
      g.info.length_y / g.info.resolution > H - 0.5 && g.info.length_y / g.info.resolution < H + 0.5, "the grid's size");
    g.data.forEach((d, L) => {
      for (let j = 0; j < H; j++) for (let i = 0; i < W; i++) {
        const col = W - 1 - i, row = H - 1 - j;
        check(d.data[j * W + i] === 1000 * L + 100 * row + col, `layer ${L} (${i}, ${j}): ${d.data[j * W + i]}`);
      }
    });
  }

  if (failures > 0) {
    console.error(`${failures} check(s) failed`);
    process.exit(1);
  }
  console.log(`ok: ${streamed.length} messages on ${topics.size} topics`);
}

main().catch((e) => { console.error("FAIL: " + (e.stack || e)); process.exit(1); });
