// A ground station built with node-mavlink (independent of our codec), for the operator-mode
// loopback flight (tests/mavlink/loopback_test.cpp): system 255, component 190 (a GCS).
//   node gcs_script.js NPM_PREFIX PORT
// Sends a HEARTBEAT every second and, counted from its start, MAV_CMD_NAV_TAKEOFF at 2 s, a
// SET_POSITION_TARGET_LOCAL_NED goal at 6 s (PX4's NED: north 0.6, east 1.6, down -1.5 m,
// heading 0 (north): the firmware's ENU (1.6, 0.6, 1.5), yaw 90 deg, the circle's direction at its start), a PAMPC_TRAJECTORY circle at 12 s
// (centre NED (0.6, 1.0, -1.5), radius 0.6 m, 1 lap at 0.6 m/s heading along the path: it starts
// at the goal) and MAV_CMD_NAV_LAND at 20 s, all
// to the board (system 1, component 191); the parameter protocol: PARAM_REQUEST_LIST at 3 s,
// PARAM_SET max_bodyrate_xy = 0.15 (changes the flight) and max_thrust = 1 (refused: below
// min_thrust) at 5.5 s. Collects COMMAND_ACK results, PARAM_VALUE and STATUSTEXT (chunks joined by
// id). On SIGTERM prints key=value lines and exits 0.
'use strict';
const dgram = require('dgram');
const path = require('path');

const [prefix, portArg] = process.argv.slice(2);
const mav = require(path.join(prefix, 'node_modules', 'node-mavlink'));
const { common, minimal, MavLinkProtocolV2, MavLinkData, MavLinkPacketField } = mav;
const port = Number(portArg);
if (!(port > 0)) {
  console.error('usage: node gcs_script.js NPM_PREFIX PORT');
  process.exit(2);
}

// PAMPC_TRAJECTORY (44102, hal/linux/mavlink/pampc.xml) written out by hand from the XML in
// MAVLink's wire order (the cross-check holds our codec's table to mavlink-mappings-gen's).
class Trajectory extends MavLinkData {}
Trajectory.MSG_ID = 44102;
Trajectory.MSG_NAME = 'PAMPC_TRAJECTORY';
Trajectory.PAYLOAD_LENGTH = 145;
Trajectory.MAGIC_NUMBER = 102;
Trajectory.FIELDS = [
  new MavLinkPacketField('x', 'x', 0, false, 4, 'float[]', 'm', 8),
  new MavLinkPacketField('y', 'y', 32, false, 4, 'float[]', 'm', 8),
  new MavLinkPacketField('z', 'z', 64, false, 4, 'float[]', 'm', 8),
  new MavLinkPacketField('heading', 'heading', 96, false, 4, 'float[]', 'rad', 8),
  new MavLinkPacketField('speed', 'speed', 128, false, 4, 'float', 'm/s'),
  new MavLinkPacketField('radius', 'radius', 132, false, 4, 'float', 'm'),
  new MavLinkPacketField('laps', 'laps', 136, false, 4, 'float', ''),
  new MavLinkPacketField('target_system', 'target_system', 140, false, 1, 'uint8_t', ''),
  new MavLinkPacketField('target_component', 'target_component', 141, false, 1, 'uint8_t', ''),
  new MavLinkPacketField('kind', 'kind', 142, false, 1, 'uint8_t', ''),
  new MavLinkPacketField('count', 'count', 143, false, 1, 'uint8_t', ''),
  new MavLinkPacketField('yaw_mode', 'yaw_mode', 144, false, 1, 'uint8_t', ''),
];

function message(clazz, values) {
  const msg = new clazz();
  for (const f of clazz.FIELDS) {
    const v = values[f.source];
    if (v !== undefined) msg[f.name] = Array.isArray(v) ? [...v] : v;
  }
  return msg;
}
function snake(data, clazz) {
  const out = {};
  for (const f of clazz.FIELDS) out[f.source] = data[f.name];
  return out;
}

const gcs = new MavLinkProtocolV2(255, 190);
let seq = 0;
const sock = dgram.createSocket('udp4');
function send(clazz, values) {
  sock.send(gcs.serialize(message(clazz, values), seq++ & 0xff), port, '127.0.0.1');
}
function command(cmd) {
  send(common.CommandLong, {
    param1: 0, param2: 0, param3: 0, param4: 0, param5: 0, param6: 0, param7: 0,
    command: cmd, target_system: 1, target_component: 191, confirmation: 0,
  });
}

const result = { ack_takeoff: -1, ack_land: -1, param_count: -1, max_bodyrate_xy: NaN, max_thrust: NaN };
const paramIndices = new Set();
const texts = [];
const chunks = new Map();  // id -> text so far
// PAMPC_TELEMETRY (44101) is the project's own message (pampc.xml, CRC_EXTRA 129): counted by
// id, not decoded (node-mavlink's registry has no class for it).
let telemetry = 0;
const splitter = new mav.MavLinkPacketSplitter({}, { magicNumbers: { ...mav.MSG_ID_MAGIC_NUMBER, 44101: 129 } });
const parser = splitter.pipe(new mav.MavLinkPacketParser());
parser.on('data', (p) => {
  if (p.header.msgid === 44101) {
    telemetry++;
  } else if (p.header.msgid === common.ParamValue.MSG_ID) {
    const v = snake(p.protocol.data(p.payload, common.ParamValue), common.ParamValue);
    paramIndices.add(v.param_index);
    result.param_count = v.param_count;
    const id = String(v.param_id).replace(/\0+$/, '');
    if (id === 'max_bodyrate_xy') result.max_bodyrate_xy = v.param_value;
    if (id === 'max_thrust') result.max_thrust = v.param_value;
  } else if (p.header.msgid === common.CommandAck.MSG_ID) {
    const a = snake(p.protocol.data(p.payload, common.CommandAck), common.CommandAck);
    if (a.command === 22) result.ack_takeoff = a.result;
    if (a.command === 21) result.ack_land = a.result;
  } else if (p.header.msgid === common.StatusText.MSG_ID) {
    const t = snake(p.protocol.data(p.payload, common.StatusText), common.StatusText);
    const text = String(t.text).replace(/\0+$/, '');
    if (!t.id) {
      texts.push(text);
    } else {
      const sofar = (chunks.get(t.id) || '') + text;
      if (text.length < 50) {
        texts.push(sofar);
        chunks.delete(t.id);
      } else {
        chunks.set(t.id, sofar);
      }
    }
  }
});
sock.on('message', (msg) => splitter.write(msg));

const t0 = Date.now();
const done = { takeoff: false, goal: false, circle: false, land: false, list: false, set: false };
function paramSet(id, value) {
  send(common.ParamSet, { param_value: value, target_system: 1, target_component: 191, param_id: id, param_type: 9 });
}
sock.bind(0, '127.0.0.1', () => {
  setInterval(() => send(minimal.Heartbeat, {
    custom_mode: 0, type: 6, autopilot: 8, base_mode: 0, system_status: 4, mavlink_version: 3,
  }), 1000);
  send(minimal.Heartbeat, { custom_mode: 0, type: 6, autopilot: 8, base_mode: 0, system_status: 4, mavlink_version: 3 });
  setInterval(() => {
    const t = (Date.now() - t0) / 1000;
    if (!done.takeoff && t >= 2) { done.takeoff = true; command(22); }
    if (!done.goal && t >= 6) {
      done.goal = true;
      send(common.SetPositionTargetLocalNed, {
        time_boot_ms: 0, x: 0.6, y: 1.6, z: -1.5, vx: 0, vy: 0, vz: 0, afx: 0, afy: 0, afz: 0,
        yaw: 0, yaw_rate: 0, type_mask: 2552, target_system: 1, target_component: 191,
        coordinate_frame: 1,
      });
    }
    if (!done.circle && t >= 12) {
      done.circle = true;
      send(Trajectory, {
        x: [0.6, 0, 0, 0, 0, 0, 0, 0], y: [1.0, 0, 0, 0, 0, 0, 0, 0], z: [-1.5, 0, 0, 0, 0, 0, 0, 0],
        heading: [0, 0, 0, 0, 0, 0, 0, 0], speed: 0.6, radius: 0.6, laps: 1,
        target_system: 1, target_component: 191, kind: 1, count: 0, yaw_mode: 1,
      });
    }
    if (!done.land && t >= 20) { done.land = true; command(21); }
    if (!done.list && t >= 3) {
      done.list = true;
      send(common.ParamRequestList, { target_system: 1, target_component: 191 });
    }
    if (!done.set && t >= 5.5) {
      done.set = true;
      paramSet('max_bodyrate_xy', 0.15);
      paramSet('max_thrust', 1.0);
    }
  }, 10);
});

process.on('SIGTERM', () => {
  for (const [k, v] of Object.entries(result)) console.log(`${k}=${v}`);
  console.log(`param_values_distinct=${paramIndices.size}`);
  console.log(`telemetry=${telemetry}`);
  console.log(`status_texts=${texts.join('|')}`);
  process.exit(0);
});
