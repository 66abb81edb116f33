// Cross-check of our MAVLink v2 codec against an independent implementation: node-mavlink with
// the message classes of mavlink-mappings (generated from the official XML), and, for our own
// PAMPC_POI, a class built from hal/linux/mavlink/pampc.xml by mavlink-mappings-gen (which also
// computes its CRC_EXTRA).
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
];
const refIds = ref.map(([id]) => id);
// The C++ side computes the covariances in float: i-th = 0.001f * float(i+1) rounded to float.
for (const k of ['pose_covariance', 'velocity_covariance']) ref[1][1][k] = ref[1][1][k].map(f32);

const camel = (s) => s.replace(/_([a-z])/g, (_, c) => c.toUpperCase());

function equalValue(a, b) {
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

// ---- PAMPC_POI class from our XML, by mavlink-mappings-gen ----
async function poiClass() {
  const xml = fs.readFileSync(xmlPath, 'utf8');
  const { messageDefs } = await new gen.XmlDataSource().parse(xml);
  const def = messageDefs.find((m) => m.source.name === 'PAMPC_POI');
  if (!def) throw new Error('PAMPC_POI not in ' + xmlPath);
  // Wire order: base fields sorted by element size (stable), then extensions in XML order.
  const base = def.fields.filter((f) => !f.extension).sort((a, b) => b.fieldSize - a.fieldSize);
  const ext = def.fields.filter((f) => f.extension);
  let offset = 0;
  const fields = [...base, ...ext].map((f) => {
    const type = f.arrayLength ? f.itemType + '[]' : f.fieldType;
    const pf = new MavLinkPacketField(f.source.name, f.name, offset, f.extension, f.fieldSize, type, f.units, f.arrayLength || undefined);
    offset += f.size;
    return pf;
  });
  class PampcPoi extends MavLinkData {}
  PampcPoi.MSG_ID = Number(def.id);
  PampcPoi.MSG_NAME = 'PAMPC_POI';
  PampcPoi.PAYLOAD_LENGTH = offset;
  PampcPoi.MAGIC_NUMBER = def.magic;
  PampcPoi.FIELDS = fields;
  return PampcPoi;
}

function classes(Poi) {
  return {
    0: minimal.Heartbeat, 331: common.Odometry, 82: common.SetAttitudeTarget, 44100: Poi,
    84: common.SetPositionTargetLocalNed, 76: common.CommandLong, 77: common.CommandAck,
    253: common.StatusText,
    20: common.ParamRequestRead, 21: common.ParamRequestList, 22: common.ParamValue,
    23: common.ParamSet,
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
  const Poi = await poiClass();
  console.log(`PAMPC_POI: id ${Poi.MSG_ID}, CRC_EXTRA ${Poi.MAGIC_NUMBER} (mavlink-mappings-gen from ${path.basename(xmlPath)})`);
  const cls = classes(Poi);
  const magic = { ...mav.MSG_ID_MAGIC_NUMBER, 44100: Poi.MAGIC_NUMBER };
  for (const id of Object.keys(cls).map(Number).filter((id) => id !== 44100)) {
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
    if (typeof fields.time_usec === 'string') fields.time_usec = BigInt(fields.time_usec);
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
  console.log('OK: HEARTBEAT, ODOMETRY, SET_ATTITUDE_TARGET, PAMPC_POI, SET_POSITION_TARGET_LOCAL_NED, ' +
              'COMMAND_LONG, COMMAND_ACK, STATUSTEXT, PARAM_REQUEST_READ, PARAM_REQUEST_LIST, PARAM_VALUE, ' +
              'PARAM_SET agree field for field in both directions, byte for byte, and in CRC_EXTRA and lengths');
}

main().catch((e) => { console.error('FAIL: ' + (e && e.stack || e)); process.exit(1); });
