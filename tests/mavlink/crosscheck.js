// Cross-check of our MAVLink v2 codec against an independent implementation: node-mavlink with
// the message classes of mavlink-mappings (generated from the official XML), and, for our own
// messages (every message of hal/linux/mavlink/pampc.xml: PAMPC_POI, PAMPC_TELEMETRY,
// PAMPC_TRAJECTORY), classes
// built from that XML with mavlink-mappings-gen's parser (which also computes their CRC_EXTRA).
//   (a) our encoder's bytes (written by mavlink_crosscheck_tool) -> node-mavlink decodes ->
//       every field equals the reference value below;
//   (b) node-mavlink encodes the same reference messages -> our decoder parses -> every field
//       equals the reference value;
//   (c) with the same system / component ids and sequence numbers, node-mavlink's frames and
//       ours are the same bytes (payload truncation included), frame by frame;
//   (d) for every message id our decoder knows, our CRC_EXTRA and payload lengths equal
//       mavlink-mappings' MAGIC_NUMBER, PAYLOAD_LENGTH and the length of its base fields.
// Any mismatch, CRC error, missing or extra frame exits non-zero.
'use strict';
const fs = require('fs');
const path = require('path');
const { execFileSync } = require('child_process');

const [tool, prefix, xmlPath, work] = process.argv.slice(2);
const req = (m) => require(path.join(prefix, 'node_modules', m));
const mav = req('node-mavlink');
const gen = req('mavlink-mappings-gen/dist/generator/datasource.js');
const { minimal, common, MavLinkData, MavLinkPacketField, MavLinkProtocolV2 } = mav;

let failures = 0;
function fail(msg) { console.error('MISMATCH: ' + msg); failures++; }

// ---- reference values (the same as in crosscheck_tool.cpp) ----
const f32 = Math.fround;
// One entry per frame, in the order crosscheck_tool.cpp encodes them: [msgid, fields].
const ref = [
  [0, { custom_mode: 0x01020304, type: 18, autopilot: 8, base_mode: 0x81, system_status: 4, mavlink_version: 3 }],
  [331, {
    time_usec: 1234567890123n, x: 1.5, y: -2.25, z: -3.125, q: [0.5, -0.5, 0.5, -0.5],
    vx: 0.75, vy: -0.375, vz: 0.1875, rollspeed: 0.01, pitchspeed: -0.02, yawspeed: 0.03,
    pose_covariance: Array.from({ length: 21 }, (_, i) => f32(0.001) * (i + 1)),
    velocity_covariance: Array.from({ length: 21 }, (_, i) => f32(-0.002) * (i + 1)),
    frame_id: 1, child_frame_id: 12, reset_counter: 7, estimator_type: 3, quality: 87,
  }],
  [82, {
    time_boot_ms: 987654, q: [1, 0, 0, 0], body_roll_rate: 0.25, body_pitch_rate: -0.5,
    body_yaw_rate: 1.25, thrust: 0.4375, target_system: 1, target_component: 1, type_mask: 128,
    thrust_body: [0, 0, 0],
  }],
  [44100, {
    time_usec: 42424242n, x: 3, y: 0.5, z: -0.25, vx: -0.125, vy: 0.0625, vz: 0,
    tracked_features: 313, frame_id: 1, flags: 1,
  }],
  // The operator link (issue 13). A position goal 1.5 m north, 2.25 m west, 3 m up, heading
  // east (yaw pi/2), with velocity / acceleration values a position-only mask ignores.
  [84, {
    time_boot_ms: 4242, x: 1.5, y: -2.25, z: -3, vx: 0.125, vy: -0.25, vz: 0.5, afx: -1, afy: 2,
    afz: -4, yaw: f32(Math.PI / 2), yaw_rate: -0.75, type_mask: 2552, target_system: 1,
    target_component: 1, coordinate_frame: 1,
  }],
  [76, {
    param1: -1, param2: 0.5, param3: 0, param4: f32(Math.PI), param5: 47.25, param6: -122.5,
    param7: 2.5, command: 22, target_system: 1, target_component: 191, confirmation: 3,
  }],
  // With every extension field (result_param2 negative) ...
  [77, { command: 22, result: 5, progress: 40, result_param2: -123456, target_system: 255, target_component: 190 }],
  // ... and without: the payload truncates to one byte (command 22, result ACCEPTED = 0).
  [77, { command: 22, result: 0, progress: 0, result_param2: 0, target_system: 0, target_component: 0 }],
  // A text of the full 50 characters (no terminating NUL) with both extensions ...
  [253, { severity: 4, text: 'PAMPC: estimate lost, holding position (50 chars).', id: 0x1234, chunk_seq: 2 }],
  // ... and a short one without: the payload ends with the text.
  [253, { severity: 6, text: 'offboard goal accepted', id: 0, chunk_seq: 0 }],
  // The parameter protocol. A read by name (-1: the NUL padding of the 13-byte id truncates
  // away) and by index with a full 16-byte id (no terminating NUL) ...
  [20, { param_index: -1, target_system: 1, target_component: 1, param_id: 'MPC_THR_HOVER' }],
  [20, { param_index: 7, target_system: 1, target_component: 191, param_id: 'PAMPC_MAX_THRUST' }],
  // ... a list request to every component of system 1 (target_component 0: one byte) ...
  [21, { target_system: 1, target_component: 0 }],
  // ... two values (16-byte id as REAL32 = 9, a short id as INT32 = 6) and a set.
  [22, { param_id: 'PAMPC_MAX_THRUST', param_value: f32(19.62), param_type: 9, param_count: 42, param_index: 7 }],
  [22, { param_id: 'PAMPC_OP_MODES', param_value: 1, param_type: 6, param_count: 42, param_index: 41 }],
  [23, { target_system: 1, target_component: 191, param_id: 'PAMPC_HOVER_THR', param_value: 0.4375, param_type: 9 }],
  // PAMPC_TELEMETRY (ours, pampc.xml). A full plan: a distinct value in every array element, the
  // point of interest behind the camera (NaN) at one plan point in poi_u and another in poi_v;
  // plan_points (the last byte) is non-zero, so all 197 bytes go out ...
  [44101, {
    time_usec: 9876543210987n, tick: 123456,
    x: [1.25, 1.75, 2.25, 2.75, 3.25, 3.75, 4.25, 4.75],
    y: [-0.375, -0.625, -0.875, -1.125, -1.375, -1.625, -1.875, -2.125],
    z: [-3.0625, -3.1875, -3.3125, -3.4375, -3.5625, -3.6875, -3.8125, -3.9375],
    poi_u: [12.5, 28.5, 44.5, 60.5, 76.5, NaN, 108.5, 124.5],
    poi_v: [-7.75, 1.25, 10.25, 19.25, 28.25, 37.25, NaN, 55.25],
    plan_dt: 0.125, feedback_us: 321.5, prepare_us: 1234.25, total_us: 1789.75,
    fallback_reasons: 0x0105, qp_iterations: 17, operator_mode: 4, source: 1, solver_status: 2,
    solver_layer: 3, plan_points: 8,
  }],
  // ... and a tick without a plan yet: positions zero, no point of interest (NaN everywhere),
  // timings set, everything after total_us zero: the payload truncates to 188 bytes.
  [44101, {
    time_usec: 5000n, tick: 7,
    x: Array(8).fill(0), y: Array(8).fill(0), z: Array(8).fill(0),
    poi_u: Array(8).fill(NaN), poi_v: Array(8).fill(NaN),
    plan_dt: 0.0625, feedback_us: 250.5, prepare_us: 0, total_us: 1500,
    fallback_reasons: 0, qp_iterations: 0, operator_mode: 0, source: 0, solver_status: 0,
    solver_layer: 0, plan_points: 0,
  }],
  // PAMPC_TRAJECTORY (ours, pampc.xml). A circle flown along the path: centre in x[0], y[0], z[0],
  // count 0 (a zero inside the payload stays), yaw_mode 1 (the last byte): all 145 bytes go out ...
  [44102, {
    x: [3.75, 0, 0, 0, 0, 0, 0, 0], y: [-1.5, 0, 0, 0, 0, 0, 0, 0], z: [-2.5, 0, 0, 0, 0, 0, 0, 0],
    heading: Array(8).fill(0),
    speed: 1.5, radius: 2.25, laps: 2.5,
    target_system: 1, target_component: 191, kind: 1, count: 0, yaw_mode: 1,
  }],
  // ... eight waypoints, a distinct value in every array element, the heading kept (NaN) at
  // waypoint 3; yaw_mode 0 (a circle's only) truncates away: 144 bytes ...
  [44102, {
    x: [0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5],
    y: [-0.25, -1.25, -2.25, -3.25, -4.25, -5.25, -6.25, -7.25],
    z: [-1.0625, -1.125, -1.1875, -1.25, -1.3125, -1.375, -1.4375, -1.5625],
    heading: [0.125, 0.375, 0.625, NaN, -0.875, 1.625, -2.375, 3.125],
    speed: 0.75, radius: 0, laps: 0,
    target_system: 1, target_component: 191, kind: 2, count: 8, yaw_mode: 0,
  }],
  // ... and a circle facing the centre (yaw_mode 0, count 0): the payload ends with kind, 143 bytes.
  [44102, {
    x: [-0.5, 0, 0, 0, 0, 0, 0, 0], y: [0.75, 0, 0, 0, 0, 0, 0, 0], z: [-1.75, 0, 0, 0, 0, 0, 0, 0],
    heading: Array(8).fill(0),
    speed: 0.875, radius: 1.125, laps: 1,
    target_system: 1, target_component: 191, kind: 1, count: 0, yaw_mode: 0,
  }],
  // TIMESYNC (int64 fields, two uint8 extensions). A request (tc1 0, the targets 0 truncate away:
  // 16 bytes) and an answer with a negative tc1, addressed to system 1 / component 191 (18 bytes).
  [111, { tc1: 0n, ts1: 0x0102030405060708n, target_system: 0, target_component: 0 }],
  [111, { tc1: -1234567890123456789n, ts1: 987654321012n, target_system: 1, target_component: 191 }],
];
const refIds = ref.map(([id]) => id);
// The C++ side computes the covariances in float: i-th = 0.001f * float(i+1) rounded to float.
for (const k of ['pose_covariance', 'velocity_covariance']) ref[1][1][k] = ref[1][1][k].map(f32);

const camel = (s) => s.replace(/_([a-z])/g, (_, c) => c.toUpperCase());

// NaN (a float field's "none") equals NaN and nothing else; our decoder prints it as "NaN"
// (JSON has no NaN). Its bits are checked by the byte-for-byte comparison (c).
const isNaNValue = (v) => (typeof v === 'number' && Number.isNaN(v)) || v === 'NaN';
function equalValue(a, b) {
  if (isNaNValue(a) || isNaNValue(b)) return isNaNValue(a) && isNaNValue(b);
  if (typeof a === 'string' || typeof b === 'string') return a === b;
  if (typeof a === 'bigint' || typeof b === 'bigint') return BigInt(a) === BigInt(b);
  if (typeof b === 'number' && !Number.isInteger(b)) return f32(a) === f32(b);
  return f32(a) === f32(b);
}
function compare(label, fields, expected) {
  for (const [name, want] of Object.entries(expected)) {
    const got = fields[name];
    if (got === undefined) { fail(`${label}.${name} missing`); continue; }
    if (Array.isArray(want)) {
      if (!Array.isArray(got) && !ArrayBuffer.isView(got)) { fail(`${label}.${name} not an array`); continue; }
      if (got.length !== want.length) { fail(`${label}.${name} length ${got.length} != ${want.length}`); continue; }
      want.forEach((w, i) => { if (!equalValue(got[i], w)) fail(`${label}.${name}[${i}] = ${got[i]}, expected ${w}`); });
    } else if (!equalValue(got, want)) {
      fail(`${label}.${name} = ${got}, expected ${want}`);
    }
  }
}

// ---- our own messages: one class per message of pampc.xml, by mavlink-mappings-gen ----
// The XML's field list as mavlink-mappings-gen parses it (names, types, element and array sizes,
// extensions) and its CRC_EXTRA (def.magic); the wire order is the one MAVLink defines: base fields
// sorted by element size (an array by its element's size), largest first, stable with respect to
// the XML order, then the extension fields in XML order.
async function dialectClasses() {
  const xml = fs.readFileSync(xmlPath, 'utf8');
  const { messageDefs } = await new gen.XmlDataSource().parse(xml);
  if (!messageDefs.length) throw new Error('no message in ' + xmlPath);
  const out = {};
  for (const def of messageDefs) {
    // Array.prototype.sort is stable (ECMAScript 2019).
    const base = def.fields.filter((f) => !f.extension).sort((a, b) => b.fieldSize - a.fieldSize);
    const ext = def.fields.filter((f) => f.extension);
    let offset = 0;
    const fields = [...base, ...ext].map((f) => {
      const type = f.arrayLength ? f.itemType + '[]' : f.fieldType;
      const pf = new MavLinkPacketField(f.source.name, f.name, offset, f.extension, f.fieldSize, type, f.units, f.arrayLength || undefined);
      offset += f.size;
      return pf;
    });
    if (offset !== def.payloadLength) throw new Error(`${def.source.name}: fields ${offset} bytes, generator ${def.payloadLength}`);
    const clazz = class extends MavLinkData {};
    Object.defineProperty(clazz, 'name', { value: def.name });
    clazz.MSG_ID = Number(def.id);
    clazz.MSG_NAME = def.source.name;
    clazz.PAYLOAD_LENGTH = offset;
    clazz.MAGIC_NUMBER = def.magic;
    clazz.FIELDS = fields;
    if (out[clazz.MSG_ID]) throw new Error(`${xmlPath}: id ${clazz.MSG_ID} twice`);
    out[clazz.MSG_ID] = clazz;
  }
  return out;
}

function classes(own) {
  return {
    0: minimal.Heartbeat, 331: common.Odometry, 82: common.SetAttitudeTarget,
    84: common.SetPositionTargetLocalNed, 76: common.CommandLong, 77: common.CommandAck,
    253: common.StatusText,
    20: common.ParamRequestRead, 21: common.ParamRequestList, 22: common.ParamValue,
    23: common.ParamSet, 111: common.TimeSync,
    ...own,
  };
}

// ---- split a byte buffer into packets with node-mavlink's own splitter + parser ----
function nodeParse(buffer, magicNumbers) {
  return new Promise((resolve, reject) => {
    const packets = [];
    let crcErrors = 0;
    const splitter = new mav.MavLinkPacketSplitter({}, { magicNumbers, onCrcError: () => { crcErrors++; } });
    const parser = splitter.pipe(new mav.MavLinkPacketParser());
    parser.on('data', (p) => packets.push(p));
    parser.on('end', () => resolve({ packets, crcErrors }));
    parser.on('error', reject);
    splitter.on('error', reject);
    splitter.end(buffer);
  });
}

function toSnakeFields(data, clazz) {
  const out = {};
  for (const f of clazz.FIELDS) out[f.source] = data[f.name];
  return out;
}

async function main() {
  const own = await dialectClasses();
  const cls = classes(own);
  const magic = { ...mav.MSG_ID_MAGIC_NUMBER };
  for (const [id, clazz] of Object.entries(own)) {
    if (mav.MSG_ID_MAGIC_NUMBER[id] !== undefined) fail(`${clazz.MSG_NAME}: id ${id} is taken by mavlink-mappings`);
    magic[id] = clazz.MAGIC_NUMBER;
    console.log(`${clazz.MSG_NAME}: id ${id}, CRC_EXTRA ${clazz.MAGIC_NUMBER}, payload ${clazz.PAYLOAD_LENGTH} ` +
                `(mavlink-mappings-gen from ${path.basename(xmlPath)})`);
  }
  for (const id of Object.keys(cls).map(Number).filter((id) => !own[id])) {
    console.log(`${cls[id].MSG_NAME}: id ${id}, CRC_EXTRA ${cls[id].MAGIC_NUMBER}, payload ${cls[id].PAYLOAD_LENGTH} (mavlink-mappings)`);
  }

  // (d) our tables against mavlink-mappings' (CRC_EXTRA, payload lengths)
  const info = JSON.parse(execFileSync(tool, ['info']).toString());
  const infoIds = info.map((m) => m.id).sort((a, b) => a - b);
  const clsIds = Object.keys(cls).map(Number).sort((a, b) => a - b);
  if (JSON.stringify(infoIds) !== JSON.stringify(clsIds)) fail(`our decoder knows ids ${JSON.stringify(infoIds)}, the cross-check covers ${JSON.stringify(clsIds)}`);
  for (const m of info) {
    const clazz = cls[m.id];
    if (!clazz) continue;
    if (m.crc_extra !== clazz.MAGIC_NUMBER) fail(`${clazz.MSG_NAME}: our CRC_EXTRA ${m.crc_extra}, node ${clazz.MAGIC_NUMBER}`);
    if (m.max_length !== clazz.PAYLOAD_LENGTH) fail(`${clazz.MSG_NAME}: our payload length ${m.max_length}, node ${clazz.PAYLOAD_LENGTH}`);
    const minNode = clazz.FIELDS.filter((f) => !f.extension).reduce((n, f) => n + f.size * (f.length || 1), 0);
    if (m.min_length !== minNode) fail(`${clazz.MSG_NAME}: our base payload length ${m.min_length}, node ${minNode}`);
  }

  // Every message the cross-check covers has at least one reference frame.
  for (const id of clsIds) if (!refIds.includes(id)) fail(`${cls[id].MSG_NAME}: no reference frame`);

  // (a) our bytes -> node
  const oursPath = path.join(work, 'ours.bin');
  execFileSync(tool, ['encode', oursPath]);
  const ours = fs.readFileSync(oursPath);
  const { packets, crcErrors } = await nodeParse(ours, magic);
  if (crcErrors) fail(`node-mavlink reported ${crcErrors} CRC error(s) on our frames`);
  const seen = packets.map((p) => p.header.msgid);
  if (JSON.stringify(seen) !== JSON.stringify(refIds)) fail(`node-mavlink saw msgids ${JSON.stringify(seen)}`);
  packets.forEach((p, i) => {
    const clazz = cls[p.header.msgid];
    if (!clazz || !ref[i] || ref[i][0] !== p.header.msgid) return;
    if (p.header.magic !== 0xfd) fail(`frame ${p.header.msgid}: not MAVLink v2`);
    if (p.header.sysid !== 42 || p.header.compid !== 191) fail(`frame ${p.header.msgid}: sysid/compid ${p.header.sysid}/${p.header.compid}`);
    const data = p.protocol.data(p.payload, clazz);
    compare(`ours->node #${i} ${clazz.MSG_NAME}`, toSnakeFields(data, clazz), ref[i][1]);
  });

  // (b) node's bytes -> ours
  const proto = new MavLinkProtocolV2(7, 8);
  const frames = [];
  let seq = 0;
  for (const [id, values] of ref) {
    const clazz = cls[id];
    const msg = new clazz();
    for (const f of clazz.FIELDS) {
      const v = values[f.source];
      if (v === undefined) throw new Error(`no reference value for ${clazz.MSG_NAME}.${f.source}`);
      msg[f.name] = Array.isArray(v) ? [...v] : v;
    }
    frames.push(proto.serialize(msg, seq++));
  }
  const nodePath = path.join(work, 'node.bin');
  fs.writeFileSync(nodePath, Buffer.concat(frames));
  const lines = execFileSync(tool, ['decode', nodePath]).toString().trim().split('\n').filter((l) => l);
  const decoded = lines.map((l) => JSON.parse(l));
  const ids = decoded.map((d) => d.msgid);
  if (JSON.stringify(ids) !== JSON.stringify(refIds)) fail(`our decoder saw msgids ${JSON.stringify(ids)}`);
  decoded.forEach((d, i) => {
    if (d.sysid !== 7 || d.compid !== 8) fail(`frame ${d.msgid}: sysid/compid ${d.sysid}/${d.compid}`);
    const fields = { ...d.fields };
    for (const k of ['time_usec', 'tc1', 'ts1']) if (typeof fields[k] === 'string') fields[k] = BigInt(fields[k]);
    const expected = ref[i] && ref[i][0] === d.msgid ? ref[i][1] : {};
    compare(`node->ours #${i} ${cls[d.msgid] ? cls[d.msgid].MSG_NAME : d.msgid}`, fields, expected);
  });

  // (c) the same bytes: our encoder with node's ids (7, 8) and sequence numbers (0, 1, ...)
  const oursSamePath = path.join(work, 'ours_7_8.bin');
  execFileSync(tool, ['encode', oursSamePath, '7', '8']);
  const oursSame = fs.readFileSync(oursSamePath);
  let offset = 0;
  frames.forEach((nodeFrame, i) => {
    const ourFrame = oursSame.subarray(offset, offset + nodeFrame.length);
    if (!ourFrame.equals(nodeFrame)) {
      fail(`#${i} ${cls[ref[i][0]].MSG_NAME}: bytes differ\n  node ${nodeFrame.toString('hex')}\n  ours ${ourFrame.toString('hex')}`);
    }
    offset += nodeFrame.length;
  });
  if (offset !== oursSame.length) fail(`our frames are ${oursSame.length} bytes, node's ${offset}`);
  console.log(`same bytes checked: ${frames.length} frames, wire payload lengths ${frames.map((f) => f[1]).join(' ')}`);

  if (failures) {
    console.error(`FAIL: ${failures} mismatch(es) between our codec and node-mavlink`);
    process.exit(1);
  }
  const names = Object.keys(cls).map(Number).sort((a, b) => a - b).map((id) => cls[id].MSG_NAME);
  console.log(`OK: ${names.join(', ')} agree field for field in both directions, byte for byte, ` +
              'and in CRC_EXTRA and lengths');
}

main().catch((e) => { console.error('FAIL: ' + (e && e.stack || e)); process.exit(1); });
